"""Darknet ``.cfg`` and ``.weights`` files: parsing, shape inference, weights I/O.

Shared by the ONNX converter (:mod:`camrange.detect.darknet`) and the numpy
reference forward pass (:mod:`camrange.detect.darknet_reference`). Semantics
follow AlexeyAB/darknet (``src/parser.c``, ``src/convolutional_layer.c``,
``src/maxpool_layer.c``, ``src/yolo_layer.c``):

* ``[convolutional]``: ``pad=1`` means ``size // 2`` pixels, otherwise ``padding``;
  out size ``(w + 2 pad - size) // stride + 1``.
* ``[maxpool]``: ``padding`` defaults to ``size - 1``, ``padding // 2`` of it
  on the left/top; out size ``(w + padding - size) // stride + 1`` (so
  ``size=2 stride=1`` keeps the size: YOLOv3-tiny's last pool).
* ``[route]``: negative layer indices are relative; ``groups``/``group_id``
  take one channel slice of each input (YOLOv4-tiny).
* weights file: ``int32 major, minor, revision``, then ``seen`` as int64 if
  ``major * 10 + minor >= 2`` else int32, then float32 parameters layer by
  layer: biases, [BN scales, rolling mean, rolling variance], conv weights
  ``(filters, channels / groups, size, size)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from camrange.errors import CamrangeError
from camrange.paths import is_folder
from camrange.textfiles import NotTextError, decode_text, os_reason

__all__ = [
    "ACTIVATIONS",
    "ConvLayer",
    "DarknetModel",
    "Layer",
    "MaxPoolLayer",
    "RouteLayer",
    "ShortcutLayer",
    "UpsampleLayer",
    "WeightsHeader",
    "YoloLayer",
    "load_darknet",
    "parse_cfg",
    "read_weights",
    "write_weights",
]

#: Activations the converter and the reference implement.
ACTIVATIONS: tuple[str, ...] = ("linear", "leaky", "mish", "logistic", "relu", "swish")
BN_EPS = 1e-5  # AlexeyAB/darknet normalize_cpu: (x - mean) / sqrt(var + .00001f)


@dataclass(frozen=True)
class Section:
    """One ``[section]`` of a cfg file: its kind, options and starting line."""

    kind: str
    options: dict[str, str]
    line: int


@dataclass(frozen=True)
class WeightsHeader:
    """The version header of a ``.weights`` file (``seen`` = images seen in training)."""

    major: int
    minor: int
    revision: int
    seen: int

    @property
    def seen_is_int64(self) -> bool:
        """Whether ``seen`` is stored as 64 bits (format version 0.2 and later)."""
        return (self.major * 10 + self.minor) >= 2 and self.major < 1000 and self.minor < 1000


@dataclass(frozen=True, eq=False)
class ConvLayer:
    """``[convolutional]``; ``scale/mean/variance`` are ``None`` without batch norm."""

    filters: int
    size: int
    stride: int
    pad: int
    groups: int
    activation: str
    weight: np.ndarray  # (filters, in_channels // groups, size, size) float32
    bias: np.ndarray  # (filters,) float32: BN beta, or the conv bias
    scale: np.ndarray | None = None  # (filters,) BN gamma
    mean: np.ndarray | None = None
    variance: np.ndarray | None = None


@dataclass(frozen=True)
class MaxPoolLayer:
    """``[maxpool]`` with Darknet's total ``padding`` (``padding // 2`` before)."""

    size: int
    stride: int
    padding: int


@dataclass(frozen=True)
class UpsampleLayer:
    """``[upsample]``: nearest-neighbour by an integer ``stride``."""

    stride: int


@dataclass(frozen=True)
class RouteLayer:
    """``[route]``: absolute layer indices, and the channel group to take of each."""

    layers: tuple[int, ...]
    groups: int = 1
    group_id: int = 0


@dataclass(frozen=True)
class ShortcutLayer:
    """``[shortcut]``: ``activation(previous + layers[source])``."""

    source: int
    activation: str


@dataclass(frozen=True)
class YoloLayer:
    """``[yolo]``: the anchors (w, h, input px) of this head and the box decoding."""

    anchors_wh: tuple[tuple[float, float], ...]
    classes: int
    scale_x_y: float = 1.0


Layer = ConvLayer | MaxPoolLayer | UpsampleLayer | RouteLayer | ShortcutLayer | YoloLayer


@dataclass(frozen=True, eq=False)
class DarknetModel:
    """A parsed network: layers with their weights and output shapes ``(C, H, W)``."""

    input_size_wh: tuple[int, int]
    channels: int
    layers: list[Layer]
    shapes: list[tuple[int, int, int]]
    header: WeightsHeader
    cfg_path: Path
    yolo_indices: list[int] = field(default_factory=list)

    @property
    def yolo_layers(self) -> list[YoloLayer]:
        """The ``[yolo]`` layers in cfg order."""
        return [layer for layer in self.layers if isinstance(layer, YoloLayer)]

    @property
    def num_classes(self) -> int:
        """Number of classes the ``[yolo]`` layers predict."""
        return self.yolo_layers[0].classes


def parse_cfg(path: str | Path) -> list[Section]:
    """Parse a Darknet cfg into sections (comments ``#``/``;`` and blank lines skipped).

    Raises
    ------
    CamrangeError
        Naming the file and line of an option outside a section or without
        ``=``; or the file is binary (a ``.weights`` file given as the cfg) or
        not UTF-8 text. A byte-order mark is read as every text file's
        (:func:`camrange.textfiles.decode_text`): a UTF-8 one dropped, a
        UTF-16 or UTF-32 one (Windows PowerShell's ``>``) decoding the file.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _unreadable(path, "Darknet cfg", exc) from exc
    try:
        lines = decode_text(data).splitlines()  # as every text file: UTF-16 after its byte-order mark too
    except UnicodeDecodeError as exc:
        if isinstance(exc, NotTextError) and exc.wide is not None:  # UTF-16 without its mark
            raise CamrangeError(f"{path}: not a Darknet cfg ({exc.reason})") from None  # as other texts
        if b"\0" in data:  # NULs that are no UTF-16 or UTF-32 after a mark (decoded above): binary
            raise CamrangeError(
                f"{path}: binary data, not a Darknet cfg (text); are the cfg and the weights swapped?"
            ) from None
        encoding = "UTF-8" if exc.encoding.startswith("utf-8") else exc.encoding.upper()
        offset = exc.start + len(data) - len(exc.object)  # utf-8-sig decodes the bytes after its mark
        raise CamrangeError(
            f"{path}: not {encoding} text (byte 0x{data[offset]:02x} at offset {offset}), "
            "not a Darknet cfg (save it as UTF-8)"
        ) from None
    sections: list[Section] = []
    for number, raw in enumerate(lines, start=1):
        line = raw.split("#", 1)[0].split(";", 1)[0].strip()
        if not line:
            continue
        if line.startswith("["):
            if not line.endswith("]"):
                raise CamrangeError(f"{path}:{number}: unterminated section header {line!r}")
            sections.append(Section(line[1:-1].strip().lower(), {}, number))
        elif "=" in line and sections:
            key, value = line.split("=", 1)
            sections[-1].options[key.strip()] = value.strip()
        else:
            raise CamrangeError(f"{path}:{number}: expected '[section]' or 'key=value', got {line!r}")
    if not sections or sections[0].kind not in ("net", "network"):
        raise CamrangeError(f"{path}: a Darknet cfg starts with a [net] section")
    return sections


def _unreadable(path: Path, what: str, exc: OSError) -> CamrangeError:
    """``cannot read Darknet cfg F: no such file``, as every input that cannot be read is said.

    A folder is ``a folder, not a file`` (its ``read_bytes`` says ``Is a
    directory``, or ``Permission denied`` where it may not be opened).
    """
    folder = isinstance(exc, IsADirectoryError) or (isinstance(exc, PermissionError) and is_folder(path))
    return CamrangeError(f"cannot read {what} {path}: {'a folder, not a file' if folder else os_reason(exc)}")


def read_weights(path: str | Path) -> tuple[WeightsHeader, np.ndarray]:
    """Read a ``.weights`` file: the header and all parameters as one float32 array."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _unreadable(path, "Darknet weights", exc) from exc
    if len(data) < 16:
        raise CamrangeError(f"{path}: too short for a Darknet weights file ({len(data)} bytes)")
    major, minor, revision = (int(v) for v in np.frombuffer(data, "<i4", 3))
    probe = WeightsHeader(major, minor, revision, 0)
    offset = 20 if probe.seen_is_int64 else 16
    if len(data) < offset or (len(data) - offset) % 4:
        raise CamrangeError(f"{path}: not a Darknet weights file (size {len(data)} bytes)")
    seen = int(np.frombuffer(data, "<i8" if offset == 20 else "<i4", 1, 12)[0])
    values = np.frombuffer(data, "<f4", offset=offset)
    return WeightsHeader(major, minor, revision, seen), values


def write_weights(
    path: str | Path,
    arrays: Sequence[np.ndarray],
    version: tuple[int, int, int] = (0, 2, 0),
    seen: int = 0,
) -> Path:
    """Write a ``.weights`` file: header then *arrays* flattened, in order, as float32.

    For each convolution pass ``bias, [scale, mean, variance,] weight``.
    """
    header = WeightsHeader(*version, seen)
    path = Path(path)
    with path.open("wb") as f:
        f.write(np.array(version, "<i4").tobytes())
        f.write(np.array([seen], "<i8" if header.seen_is_int64 else "<i4").tobytes())
        for a in arrays:
            f.write(np.asarray(a, "<f4").ravel().tobytes())
    return path


def _int(sec: Section, key: str, default: int | None, path: Path) -> int:
    value = sec.options.get(key)
    if value is None:
        if default is None:
            raise CamrangeError(f"{path}:{sec.line}: [{sec.kind}] needs '{key}'")
        return default
    try:
        return int(value)
    except ValueError as exc:
        raise CamrangeError(f"{path}:{sec.line}: [{sec.kind}] {key}={value!r} is not an integer") from exc


def _floats(sec: Section, key: str, path: Path) -> list[float]:
    try:
        return [float(v) for v in sec.options.get(key, "").split(",") if v.strip()]
    except ValueError as exc:
        raise CamrangeError(f"{path}:{sec.line}: [{sec.kind}] {key} must be numbers") from exc


def _check_parameters(layer: ConvLayer, where: str) -> None:
    """Refuse non-finite parameters and negative batch-norm variances (corrupt or foreign weights)."""
    arrays = {"bias": layer.bias, "weight": layer.weight}
    if layer.scale is not None and layer.mean is not None and layer.variance is not None:
        arrays["batch-norm scale"] = layer.scale
        arrays["batch-norm mean"] = layer.mean
        arrays["batch-norm variance"] = layer.variance
    for name, values in arrays.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise CamrangeError(
                f"{where}: {bad.size} of its {values.size} {name} values are not finite (NaN or inf); "
                "the weights file is corrupt"
            )
    if layer.variance is not None and (layer.variance < 0).any():
        bad = np.flatnonzero(layer.variance < 0)
        raise CamrangeError(
            f"{where}: batch-norm variance {float(layer.variance[bad[0]]):g} < 0 (filter {int(bad[0])}); "
            "the weights are corrupt or do not belong to this cfg"
        )


def load_darknet(
    cfg_path: str | Path,
    weights_path: str | Path,
    input_size_wh: tuple[int, int] | None = None,
) -> DarknetModel:
    """Parse *cfg_path*, infer every layer's shape and read its weights.

    Parameters
    ----------
    cfg_path, weights_path : str or Path
        The network description and its trained parameters.
    input_size_wh : (int, int), optional
        Run the network at this input size instead of the cfg's ``width, height``.

    Returns
    -------
    DarknetModel

    Raises
    ------
    CamrangeError
        For an unsupported layer or option (naming file, line and section),
        a shape mismatch, a weights file whose size does not fit the cfg, or
        a convolution with non-finite parameters or a negative batch-norm
        variance (naming the layer).
    """
    path = Path(cfg_path)
    sections = parse_cfg(path)
    net = sections[0]
    width = input_size_wh[0] if input_size_wh else _int(net, "width", None, path)
    height = input_size_wh[1] if input_size_wh else _int(net, "height", None, path)
    channels = _int(net, "channels", 3, path)
    header, values = read_weights(weights_path)
    cursor = 0

    def take(n: int) -> np.ndarray:
        nonlocal cursor
        if cursor + n > len(values):
            raise CamrangeError(
                f"{weights_path}: the weights file ends early: the cfg {path.name} needs more "
                f"than {len(values)} parameters"
            )
        out = np.array(values[cursor : cursor + n], np.float32)
        cursor += n
        return out

    layers: list[Layer] = []
    shapes: list[tuple[int, int, int]] = []
    yolo: list[int] = []
    c, h, w = channels, height, width
    for sec in sections[1:]:
        i = len(layers)
        where = f"{path}:{sec.line}: [{sec.kind}] (layer {i})"
        layer: Layer
        if sec.kind in ("convolutional", "conv"):
            filters, size = _int(sec, "filters", 1, path), _int(sec, "size", 1, path)
            stride = _int(sec, "stride", 1, path)
            pad = size // 2 if _int(sec, "pad", 0, path) else _int(sec, "padding", 0, path)
            groups = _int(sec, "groups", 1, path)
            act = sec.options.get("activation", "logistic")
            if act not in ACTIVATIONS:
                raise CamrangeError(f"{where}: activation {act!r} is not supported ({ACTIVATIONS})")
            if c % groups or filters % groups:
                raise CamrangeError(f"{where}: groups={groups} does not divide the channels")
            bias = take(filters)
            bn = None
            if _int(sec, "batch_normalize", 0, path):
                bn = (take(filters), take(filters), take(filters))
            weight = take(filters * (c // groups) * size * size).reshape(filters, c // groups, size, size)
            layer = ConvLayer(filters, size, stride, pad, groups, act, weight, bias, *(bn or ()))
            _check_parameters(layer, f"{weights_path}: {where}")
            c, h, w = filters, (h + 2 * pad - size) // stride + 1, (w + 2 * pad - size) // stride + 1
        elif sec.kind in ("maxpool", "max"):
            size = _int(sec, "size", 1, path)
            stride = _int(sec, "stride", 1, path)
            padding = _int(sec, "padding", size - 1, path)
            layer = MaxPoolLayer(size, stride, padding)
            h, w = (h + padding - size) // stride + 1, (w + padding - size) // stride + 1
        elif sec.kind == "upsample":
            stride = _int(sec, "stride", 2, path)
            if float(sec.options.get("scale", "1")) != 1.0 or stride < 1:
                raise CamrangeError(f"{where}: only integer stride >= 1 and scale=1 are supported")
            layer = UpsampleLayer(stride)
            h, w = h * stride, w * stride
        elif sec.kind == "route":
            refs = [int(v) for v in sec.options.get("layers", "").split(",") if v.strip()]
            absolute = tuple(r + i if r < 0 else r for r in refs)
            if not absolute or any(not 0 <= r < i for r in absolute):
                raise CamrangeError(f"{where}: layers={sec.options.get('layers')} out of range")
            if any(isinstance(layers[r], YoloLayer) for r in absolute):
                raise CamrangeError(f"{where}: routing from a [yolo] layer is not supported")
            groups, group_id = _int(sec, "groups", 1, path), _int(sec, "group_id", 0, path)
            if not 0 <= group_id < groups:
                raise CamrangeError(f"{where}: group_id={group_id} outside groups={groups}")
            ref_shapes = [shapes[r] for r in absolute]
            if len({s[1:] for s in ref_shapes}) != 1 or any(s[0] % groups for s in ref_shapes):
                raise CamrangeError(f"{where}: inputs of shapes {ref_shapes} cannot be joined")
            layer = RouteLayer(absolute, groups, group_id)
            c, h, w = sum(s[0] // groups for s in ref_shapes), ref_shapes[0][1], ref_shapes[0][2]
        elif sec.kind == "shortcut":
            ref = int(sec.options.get("from", "-3"))
            source = ref + i if ref < 0 else ref
            act = sec.options.get("activation", "linear")
            if not 0 <= source < i or act not in ACTIVATIONS:
                raise CamrangeError(f"{where}: from={ref} / activation={act} not supported")
            if shapes[source] != (c, h, w) or "weights_type" in sec.options:
                raise CamrangeError(
                    f"{where}: shapes {shapes[source]} and {(c, h, w)} differ (or weighted shortcut)"
                )
            layer = ShortcutLayer(source, act)
        elif sec.kind in ("yolo",):
            classes = _int(sec, "classes", 20, path)
            anchors = _floats(sec, "anchors", path)
            pairs = [(anchors[k], anchors[k + 1]) for k in range(0, len(anchors) - 1, 2)]
            num = _int(sec, "num", len(pairs), path)
            mask = [int(v) for v in _floats(sec, "mask", path)] or list(range(num))
            if not pairs or any(not 0 <= m < len(pairs) for m in mask):
                raise CamrangeError(f"{where}: mask {mask} does not index the {len(pairs)} anchors")
            if _int(sec, "new_coords", 0, path):
                raise CamrangeError(f"{where}: new_coords=1 (Scaled-YOLOv4) is not supported")
            if c != len(mask) * (5 + classes):
                raise CamrangeError(
                    f"{where}: expects {len(mask)} x (5 + {classes}) = "
                    f"{len(mask) * (5 + classes)} channels, the previous layer gives {c}"
                )
            scale = float(sec.options.get("scale_x_y", "1"))
            layer = YoloLayer(tuple(pairs[m] for m in mask), classes, scale)
            yolo.append(i)
        else:
            raise CamrangeError(
                f"{where}: layer type not supported (convolutional, maxpool, upsample, "
                "route, shortcut, yolo are)"
            )
        if min(c, h, w) <= 0:
            raise CamrangeError(f"{where}: output shape {(c, h, w)} is empty")
        layers.append(layer)
        shapes.append((c, h, w))
    if cursor != len(values):
        raise CamrangeError(
            f"{weights_path}: has {len(values)} parameters but {path.name} uses {cursor}; "
            "the weights do not belong to this cfg"
        )
    if not yolo:
        raise CamrangeError(f"{path}: no [yolo] layer; only YOLO detection networks are supported")
    head_classes = {layer.classes for layer in layers if isinstance(layer, YoloLayer)}
    if len(head_classes) != 1:
        raise CamrangeError(f"{path}: [yolo] layers disagree on classes: {sorted(head_classes)}")
    return DarknetModel((width, height), channels, layers, shapes, header, path, yolo)
