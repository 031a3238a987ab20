"""YOLO detectors in ONNX format, run with onnxruntime.

Pipeline: :func:`~camrange.detect.letterbox.letterbox` -> onnxruntime ->
a layout decoder (:mod:`camrange.detect.decoders`) -> confidence threshold
and class filter -> class-aware NMS (:mod:`camrange.detect.nms`) -> boxes
mapped back to image pixels.

The layout is found from the output shapes (:func:`detect_layout`) unless the
model says it in its metadata (key ``layout``) or the caller passes it. Class
names come from the metadata key ``names`` (a JSON list, a JSON object or the
Python dict text of Ultralytics exports), else from the caller, else the 80
COCO names when the model has 80 classes, else ``"0", "1", ...``. The input's
pixel format is RGB in [0, 1] unless the metadata key ``input_format`` says
``"bgr255"`` (models from camrange's converter).
"""

from __future__ import annotations

import ast
import json
import threading
from collections.abc import Sequence
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np

from camrange.detect.decoders import (
    Decoded,
    decode_darknet,
    decode_yolov5,
    decode_yolov8,
    yolov5_candidates,
)
from camrange.detect.detections import Detections, _class_names, class_ids_for
from camrange.detect.labels.coco import COCO_CLASSES
from camrange.detect.letterbox import INPUT_FORMATS, InputFormat, Letterbox, letterbox
from camrange.detect.nms import nms
from camrange.errors import CamrangeError
from camrange.textfiles import loads_json

__all__ = ["DEFAULT_INPUT_SIZE", "LAYOUTS", "Layout", "OnnxYoloDetector", "detect_layout"]

Layout = Literal["darknet", "yolov5", "yolov8"]
#: The output layouts the decoders know (see :mod:`camrange.detect.decoders`).
LAYOUTS: tuple[str, ...] = get_args(Layout)
#: Input size used when the model's input height/width are dynamic.
DEFAULT_INPUT_SIZE = 640

Shape = Sequence[int | str | None]


def _dim(d: int | str | None) -> int | None:
    return d if isinstance(d, int) and d > 0 else None


def detect_layout(
    output_shapes: Sequence[Shape], num_classes: int | None = None
) -> tuple[Layout, list[int], int]:
    """Recognise a YOLO output layout from the model's declared output shapes.

    Parameters
    ----------
    output_shapes : sequence of shapes
        One shape per model output; a dimension is an int, or a str/None when dynamic.
    num_classes : int, optional
        Number of class names known from the metadata, to break ties.

    Returns
    -------
    layout : {"darknet", "yolov5", "yolov8"}
    outputs : list of int
        Indices of the outputs the decoder uses.
    num_classes : int
        Number of classes ``C`` implied by the shapes.

    Raises
    ------
    CamrangeError
        Naming the shapes found when no layout matches.

    Examples
    --------
    >>> detect_layout([(1, 84, 8400)])
    ('yolov8', [0], 80)
    >>> detect_layout([(1, 2535, 85)])
    ('yolov5', [0], 80)
    >>> detect_layout([(1, 255, 13, 13), (1, 255, 26, 26)])
    ('darknet', [0, 1], 80)
    """
    shapes = [tuple(s) for s in output_shapes]
    three_d = [i for i, s in enumerate(shapes) if len(s) == 3]
    four_d = [i for i, s in enumerate(shapes) if len(s) == 4]
    if len(three_d) == 1:
        i = three_d[0]
        a, b = _dim(shapes[i][1]), _dim(shapes[i][2])
        if num_classes is not None and b == 5 + num_classes and a != 4 + num_classes:
            return "yolov5", [i], num_classes
        if num_classes is not None and a == 4 + num_classes and b != 5 + num_classes:
            return "yolov8", [i], num_classes
        if a is not None and (b is None or a < b) and a >= 5:
            return "yolov8", [i], a - 4
        if b is not None and (a is None or b < a) and b >= 6:
            return "yolov5", [i], b - 5
    elif four_d and len(four_d) == len(shapes):
        channels = {_dim(shapes[i][1]) for i in four_d}
        if len(channels) == 1:
            (ch,) = channels
            if ch is not None and ch % 3 == 0 and ch // 3 >= 6:
                return "darknet", four_d, ch // 3 - 5
    found = ", ".join(str(tuple("?" if _dim(d) is None else d for d in s)) for s in shapes)
    raise CamrangeError(
        f"unknown YOLO output layout: outputs {found}; expected (1, N, 5+C) [yolov5], "
        "(1, 4+C, N) [yolov8] or raw heads (1, 3*(5+C), H, W) [darknet]"
    )


def parse_names(text: str) -> tuple[str, ...] | None:
    """Class names from a metadata value: JSON list/object or a Python dict literal; None if neither.

    A dict's keys are the class ids 0 to N-1, each once (``{0: 'person', 1:
    'bicycle'}`` as Ultralytics exports write it, or JSON's ``{"0": ...}``);
    other keys (``{0: 'a', 5: 'b'}``, 1-based ids, ``'a'``, ``0.5``, ``"0"`` and
    ``"00"`` together) make it None, as do names that are not text: the ids
    would be renumbered in silence, and a class's name gives its height prior.
    """
    for parse in (json.loads, ast.literal_eval):
        try:
            value = parse(text)
        except (ValueError, SyntaxError, MemoryError, RecursionError):
            continue
        if isinstance(value, list):
            return tuple(value) if all(isinstance(v, str) for v in value) else None
        if isinstance(value, dict):
            ids = [_class_id(k) for k in value]
            if sorted(i for i in ids if i is not None) != list(range(len(ids))):
                return None
            if not all(isinstance(v, str) for v in value.values()):
                return None
            return tuple(name for _, name in sorted(zip(ids, value.values(), strict=True)))
    return None


def _class_id(key: object) -> int | None:
    """A class id of a names dict: an int, or a string of ASCII digits (JSON's keys); else None."""
    if isinstance(key, bool):
        return None
    if isinstance(key, int):
        return key
    if isinstance(key, str) and key.isascii() and key.isdigit() and len(key) < 10:
        return int(key)
    return None


class OnnxYoloDetector:
    """A YOLO detector backed by an ONNX model and onnxruntime.

    Parameters
    ----------
    model_path : str or Path
        The ``.onnx`` file.
    confidence : float
        Minimum confidence (``objectness * class probability``) of a box.
    iou : float
        IoU above which NMS drops the weaker box of the same class.
    classes : sequence of str, optional
        Keep only these class names (checked against the model's names).
    input_size : int or (int, int), optional
        Input width and height for models with a dynamic input; default the
        metadata ``input_size`` (``"W,H"``) or 640. Must match the model when
        its input size is fixed.
    layout : {"darknet", "yolov5", "yolov8"}, optional
        Override the detected output layout.
    class_names : sequence of str, optional
        Names when the model's metadata has none.
    anchors_wh, scale_x_y : optional
        Raw ``darknet`` heads only: anchors (w, h, input px) and ``scale_x_y``
        per output, in output order (see :func:`~camrange.detect.decoders.decode_darknet`).
        Read from metadata keys ``anchors``/``scale_x_y`` (JSON) when present.
    max_detections : int
        Boxes kept per image after NMS.
    pad_value : int
        Letterbox border grey level.
    input_format : {"rgb01", "bgr255"}, optional
        Pixel format the model takes; default the metadata ``input_format``,
        else ``"rgb01"`` (see :func:`~camrange.detect.letterbox.letterbox`).
    num_threads : int, optional
        onnxruntime intra-op threads (default: onnxruntime's choice).

    Raises
    ------
    CamrangeError
        If the file is missing, is not ONNX, has an input that is not an image
        ``(1, 3, H, W)`` or an output layout the decoders do not know.

    Notes
    -----
    Each box gets its best class (no multi-label output); the class filter
    then keeps the boxes whose best class is wanted, so a filtered result is
    a subset of the unfiltered one (as Ultralytics' ``classes=``). Calling the detector
    on a BGR ``uint8`` image returns :class:`Detections` in image pixels; the
    stages :meth:`preprocess`, :meth:`infer` and :meth:`postprocess` are
    public so they can be timed separately.
    """

    def __init__(
        self,
        model_path: str | Path,
        *,
        confidence: float = 0.25,
        iou: float = 0.45,
        classes: Sequence[str] | None = None,
        input_size: int | tuple[int, int] | None = None,
        layout: Layout | None = None,
        class_names: Sequence[str] | None = None,
        anchors_wh: Sequence[Sequence[tuple[float, float]]] | None = None,
        scale_x_y: Sequence[float] | None = None,
        max_detections: int = 300,
        pad_value: int = 114,
        input_format: InputFormat | None = None,
        num_threads: int | None = None,
    ) -> None:
        import onnxruntime as ort

        path = Path(model_path)
        if not path.is_file():
            there = path.exists()  # a folder named *.onnx, a FIFO: there, but not a model file
            raise CamrangeError(
                f"{path}: {'not a regular file (a folder, a FIFO?)' if there else 'model file not found'}"
            )
        options = ort.SessionOptions()
        options.log_severity_level = 3
        # the intra-op threads stop spinning when a run ends, so the pipeline's own work
        # between runs (and the read-ahead decoding) has the cores (benchmarks/measure_pipeline.py)
        options.add_session_config_entry("session.force_spinning_stop", "1")
        if num_threads:
            options.intra_op_num_threads = int(num_threads)
        try:
            self.session = ort.InferenceSession(
                str(path), sess_options=options, providers=["CPUExecutionProvider"]
            )
        except Exception as exc:  # onnxruntime raises its own unexported types
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise CamrangeError(f"{path}: not a loadable ONNX model ({first[:200]})") from exc
        self.model_path = path
        self.confidence = float(confidence)
        self.iou = float(iou)
        self.max_detections = int(max_detections)
        self.pad_value = int(pad_value)
        meta = dict(self.session.get_modelmeta().custom_metadata_map)

        inputs = self.session.get_inputs()
        if len(inputs) != 1 or len(inputs[0].shape) != 4 or _dim(inputs[0].shape[1]) not in (3, None):
            shapes = [tuple(i.shape) for i in inputs]
            raise CamrangeError(f"{path}: expected one image input (1, 3, H, W), got {shapes}")
        self.input_name = inputs[0].name
        default_size = _parse_size(meta.get("input_size"))
        self.input_size_wh = _input_size(path, inputs[0].shape, input_size, default_size)
        #: whether the model takes any input height and width (``--input-size auto`` needs it)
        self.dynamic_input = _dim(inputs[0].shape[2]) is None and _dim(inputs[0].shape[3]) is None
        pixels = input_format or meta.get("input_format", "rgb01")
        if pixels not in INPUT_FORMATS:
            raise CamrangeError(f"{path}: unknown input_format {pixels!r}; expected one of {INPUT_FORMATS}")
        self.input_format: InputFormat = pixels

        outputs = self.session.get_outputs()
        names = parse_names(meta["names"]) if "names" in meta else None
        if "names" in meta and names is None:  # ignored, the classes would be numbered in silence
            raise CamrangeError(
                f"{path}: metadata 'names' is neither a list of class names nor a dict of class ids "
                f"0 to N-1 to names: {meta['names'][:60]!r}"
            )
        if names is None and class_names is not None:
            names = tuple(class_names)
        shapes = [tuple(o.shape) for o in outputs]
        try:
            found, used, num_classes = detect_layout(shapes, len(names) if names else None)
        except CamrangeError as exc:
            raise CamrangeError(f"{path}: {exc}") from exc
        chosen = layout or meta.get("layout") or found
        if chosen not in LAYOUTS:
            raise CamrangeError(f"{path}: unknown layout {chosen!r}; expected one of {LAYOUTS}")
        self.layout: Layout = chosen
        self.output_names = [outputs[i].name for i in used]
        if names is None:
            names = COCO_CLASSES if num_classes == 80 else tuple(str(i) for i in range(num_classes))
        if len(names) != num_classes:
            raise CamrangeError(
                f"{path}: the outputs {shapes} have {num_classes} classes "
                f"but {len(names)} class names were given"
            )
        try:  # distinct, checked once here: the per-frame Detections skip the check
            self.class_names: tuple[str, ...] = _class_names(names)
        except CamrangeError as exc:
            where = "metadata 'names'" if "names" in meta else "class_names"
            raise CamrangeError(f"{path}: {where}: {str(exc).removeprefix('class_names: ')}") from exc
        self._keep_ids = None if classes is None else class_ids_for(classes, self.class_names)
        self.anchors_wh = anchors_wh if anchors_wh is not None else _json_meta(meta, "anchors", path)
        self.scale_x_y = scale_x_y if scale_x_y is not None else _json_meta(meta, "scale_x_y", path)
        # each thread's input buffer and the (image hw, pad, format) of its borders: one
        # detector serves several threads (onnxruntime's run is thread-safe)
        self._per_thread = threading.local()

    def __repr__(self) -> str:
        w, h = self.input_size_wh
        return (
            f"OnnxYoloDetector({str(self.model_path)!r}, layout={self.layout!r}, "
            f"input={w}x{h}, classes={len(self.class_names)})"
        )

    def preprocess(self, image_bgr: np.ndarray) -> tuple[np.ndarray, Letterbox]:
        """Letterbox *image_bgr* into a ``(1, 3, H, W)`` float32 blob in :attr:`input_format`."""
        return letterbox(image_bgr, self.input_size_wh, self.pad_value, input_format=self.input_format)

    def infer(self, blob: np.ndarray) -> list[np.ndarray]:
        """Run onnxruntime on a preprocessed blob; returns the used outputs."""
        return list(self.session.run(self.output_names, {self.input_name: blob}))

    def decode(self, outputs: Sequence[np.ndarray]) -> Decoded:
        """Decode raw outputs to ``(xywh (N, 4) input px, objectness (N,) | None, scores (N, C))``."""
        if self.layout == "yolov5":
            return decode_yolov5(outputs[0])
        if self.layout == "yolov8":
            return decode_yolov8(outputs[0])
        return decode_darknet(outputs, self.input_size_wh, self.anchors_wh, self.scale_x_y)

    def postprocess(self, outputs: Sequence[np.ndarray], transform: Letterbox) -> Detections:
        """Threshold, filter classes, NMS, and map the boxes back to image pixels.

        Parameters
        ----------
        outputs : sequence of numpy.ndarray
            The model outputs named by :attr:`output_names`.
        transform : Letterbox
            The map returned by :meth:`preprocess`.

        Returns
        -------
        Detections
            Boxes in image pixels (clipped to the image), highest confidence first.
        """
        # confidence <= objectness: drop most candidates before touching (N, C)
        if self.layout == "yolov5":
            xywh, objectness, scores = yolov5_candidates(outputs[0], self.confidence)
        else:
            xywh, objectness, scores = self.decode(outputs)
            if objectness is not None:
                pre = objectness >= self.confidence
                xywh, objectness, scores = xywh[pre], objectness[pre], scores[pre]
        if objectness is not None:
            scores = scores * objectness[:, None]
        best = np.argmax(scores, axis=1) if scores.shape[1] else np.zeros(len(scores), np.int64)
        conf = scores[np.arange(len(best)), best] if len(best) else best * 0.0
        keep = (conf >= self.confidence) & np.isfinite(conf) & np.isfinite(xywh).all(axis=1)
        if self._keep_ids is not None:  # filter by best class: a subset of the unfiltered output
            keep &= np.isin(best, self._keep_ids)
        xywh, conf, class_id = xywh[keep].astype(np.float64), conf[keep], best[keep]
        xyxy = np.concatenate([xywh[:, :2] - xywh[:, 2:] / 2, xywh[:, :2] + xywh[:, 2:] / 2], 1)
        idx = nms(xyxy, conf, class_id, self.iou, self.max_detections)
        # valid by construction: clipped finite boxes, finite confidences, ids < len(names)
        return Detections._of_valid(
            transform.to_image(xyxy[idx]),
            conf[idx].astype(np.float64),
            class_id[idx].astype(np.int64),
            self.class_names,
        )

    def __call__(self, image_bgr: np.ndarray, source_path: str | Path | None = None) -> Detections:
        """Detect objects in a BGR ``uint8`` image (``(H, W, 3)``); *source_path* is unused.

        The input blob is written into a buffer the detector keeps between calls
        (no 2 MB allocation per video frame), one per thread: a detector may be
        called from several threads at once (onnxruntime runs them side by side).
        """
        return self.detect(image_bgr)

    def detect(
        self, image_bgr: np.ndarray, inference_guard: AbstractContextManager[object] | None = None
    ) -> Detections:
        """:meth:`__call__` that enters *inference_guard* around the onnxruntime run only.

        The measure pipeline passes :meth:`ReadAhead.paused
        <camrange.measure.readahead.ReadAhead.paused>`, so that the next frames
        are decoded beside the pre- and post-processing but never beside the
        inference, which already has every core.
        """
        w, h = self.input_size_wh
        mine = self._per_thread
        buffer = getattr(mine, "blob", None)
        if buffer is None or buffer.shape != (1, 3, h, w):  # first call here, or a new input size
            buffer = mine.blob = np.empty((1, 3, h, w), np.float32)
            mine.geometry = ()
        # frames of one size share their borders: written for the first one only
        geometry = (np.shape(image_bgr)[:2], self.pad_value, self.input_format)
        filled, mine.geometry = mine.geometry, ()  # unknown if letterbox raises
        blob, transform = letterbox(
            image_bgr,
            self.input_size_wh,
            self.pad_value,
            out=buffer,
            input_format=self.input_format,
            fill_border=geometry != filled,
        )
        mine.geometry = geometry
        with inference_guard if inference_guard is not None else nullcontext():
            outputs = self.infer(blob)
        return self.postprocess(outputs, transform)


def _parse_size(text: str | None) -> tuple[int, int] | None:
    try:
        w, h = (int(v) for v in (text or "").replace("x", ",").split(","))
    except ValueError:
        return None
    return w, h


def _input_size(
    path: Path,
    shape: Shape,
    requested: int | tuple[int, int] | None,
    default: tuple[int, int] | None,
) -> tuple[int, int]:
    fixed_h, fixed_w = _dim(shape[2]), _dim(shape[3])
    if requested is None:
        want = None
    elif isinstance(requested, int):
        want = (requested, requested)
    else:
        want = (int(requested[0]), int(requested[1]))
    if fixed_h is not None and fixed_w is not None:
        if want is not None and want != (fixed_w, fixed_h):
            raise CamrangeError(
                f"{path}: the model's input is fixed at {fixed_w}x{fixed_h}, not {want[0]}x{want[1]}"
            )
        return fixed_w, fixed_h
    if want is None:  # the converter's recorded size is trusted; a user's must suit YOLO
        dw, dh = default or (DEFAULT_INPUT_SIZE, DEFAULT_INPUT_SIZE)
        return fixed_w or dw, fixed_h or dh
    if want[0] % 32 or want[1] % 32 or min(want) <= 0:
        raise CamrangeError(f"input size must be a positive multiple of 32, got {want}")
    return want


def _json_meta(meta: dict[str, str], key: str, path: Path) -> Any:
    if key not in meta:
        return None
    try:
        return loads_json(meta[key], f"{path}: metadata {key!r}")  # 5000 digits: named, not Python's advice
    except json.JSONDecodeError as exc:
        raise CamrangeError(f"{path}: metadata {key!r} is not JSON ({exc.msg})") from exc
    except RecursionError:
        raise CamrangeError(f"{path}: metadata {key!r} is nested too deeply") from None
