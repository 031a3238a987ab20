"""Camera files: camrange's JSON format, OpenCV calibrations (YAML, XML, JSON), KITTI calib.

The camera file (``camrange-camera/1``)::

    {
      "format": "camrange-camera/1",
      "model": "pinhole",                       # pinhole | fov_linear | fisheye | equirectangular
      "intrinsics": {"fx": 721.5, "fy": 721.5, "cx": 609.6, "cy": 172.9,
                     "width": 1242, "height": 375,
                     "k1": 0, "k2": 0, "p1": 0, "p2": 0, "k3": 0},
      "pose": {"height_m": 1.65, "pitch_deg": 0.0, "roll_deg": 0.0},
      "uncertainty": {"height_m": 0.02, "pitch_deg": 0.5, "box_px": 1.0,
                      "ground_slope_deg": 1.5},                              # optional
      "class_heights_m": {"fence": [0.86, 0.03]}                           # optional
    }

``intrinsics`` holds exactly the fields of the model's dataclass (optional
ones may be left out). Loading validates everything and raises
:class:`~camrange.errors.CamrangeError` with one line naming the file and field.
A key given twice is refused (JSON and OpenCV files alike, at any depth), and a
number beyond a float's range is said as written
(:func:`~camrange.textfiles.written_number`), as is one not 0 as written that
is too small to be told from 0 (``"fx": 1e-400``, which a float makes 0.0:
``intrinsics.fx is too small to be told from 0, got 1e-400``). A file is read
once, to its end: a FIFO, or bash's ``<(cat cam.yml)``, reads as a regular file
(:func:`read_camera_file`). An OpenCV ``FileStorage`` calibration is read in
any of its three formats, a JSON one told from a camera file by its
``"type_id": "opencv-matrix"`` (:func:`read_camera_file`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from camrange.camera._math import MAX_IMAGE_SIDE_PX
from camrange.camera._opencv_text import (
    READ_SCALARS,
    key_census,
    non_decimal,
    with_long_integers_as_floats,
    written_nodes,
    written_value,
)
from camrange.camera.base import CAMERA_MODELS, Camera, CameraModel, model_name
from camrange.camera.pinhole import Pinhole
from camrange.camera.pose import Pose, PoseUncertainty
from camrange.errors import CamrangeError
from camrange.tables import is_plain_number, read_number, shown_cell
from camrange.textfiles import (
    LongFloat,
    LongInteger,
    TinyFloat,
    field_name,
    loads_json,
    read_text,
    underflows,
    written_integer,
    written_number,
)

__all__ = [
    "FORMAT",
    "MAX_CAMERA_OFFSET_M",
    "MAX_SKEW_SHIFT_PX",
    "OPENCV_SUFFIXES",
    "camera_from_dict",
    "camera_to_dict",
    "load_camera",
    "load_camera_model",
    "read_camera_file",
    "read_camera_file_and_format",
    "read_kitti_calib",
    "read_opencv_yaml",
    "save_camera",
]

FORMAT = "camrange-camera/1"
_INT_FIELDS = {"width", "height"}


def _shown_json(value: Any) -> str:
    """*value* as JSON for a message, shortened past 24 characters."""
    text = json.dumps(value)
    return text if len(text) <= 24 else f"{text[:20]}... ({len(text)} characters)"


def _number(where: str, value: Any, *, integer: bool = False) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "a whole number" if integer else "a number"
        raise CamrangeError(f"{where} must be {kind}, got {_shown_json(value)}")
    bound = f"must be from 1 to {MAX_IMAGE_SIDE_PX} px" if integer else "is out of range"
    shown = ""
    if isinstance(value, (LongInteger, LongFloat)):
        shown = written_number(value.text)
    elif isinstance(value, int) and abs(value) > sys.float_info.max:  # from the API (JSON: a LongInteger)
        shown = written_integer(value)
    if shown:
        raise CamrangeError(f"{where} {bound}, got {shown}")
    if isinstance(value, TinyFloat):  # 1e-400: not the 0.0 a float makes of it
        tiny = bound if integer else "is too small to be told from 0"
        raise CamrangeError(f"{where} {tiny}, got {written_number(value.text)}")
    if not math.isfinite(value):
        raise CamrangeError(f"{where} must be finite, got {value}")
    if integer:
        if int(value) != value:
            raise CamrangeError(f"{where} must be a whole number, got {value}")
        if not 0 < value <= MAX_IMAGE_SIDE_PX:  # 2^40 asked numpy for 8 TiB
            raise CamrangeError(f"{where} {bound}, got {written_number(str(int(value)))}")
        return int(value)
    return float(value)


def _build(cls: type, where: str, values: Any) -> Any:
    """Construct dataclass *cls* from a mapping, naming ``where.field`` on any problem."""
    if not isinstance(values, dict):
        raise CamrangeError(f"{where} must be an object, got {json.dumps(values)}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise CamrangeError(f"{where}: unknown field {unknown[0]!r} (expected one of {', '.join(fields)})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if name not in values:
            if required:
                raise CamrangeError(f"{where}.{name} is missing")
            continue
        value = values[name]
        if name == "projection":
            if not isinstance(value, str):
                raise CamrangeError(f"{where}.{name} must be a string, got {json.dumps(value)}")
            kwargs[name] = value
        else:
            kwargs[name] = _number(f"{where}.{name}", value, integer=name in _INT_FIELDS)
    try:
        return cls(**kwargs)
    except ValueError as exc:
        message = str(exc)
        if message.startswith("uncertainty "):  # PoseUncertainty's own prefix: `uncertainty.box_px ...`
            message = message.removeprefix("uncertainty ")
        named = message.split()[0] in fields
        raise CamrangeError(f"{where}.{message}" if named else f"{where}: {message}") from exc


def camera_from_dict(doc: Any, source: str = "camera") -> Camera:
    """Build and validate a :class:`Camera` from a parsed camera-file document.

    Parameters
    ----------
    doc : dict
        The parsed JSON.
    source : str
        Name used in error messages (the file name).

    Raises
    ------
    CamrangeError
        Naming the first invalid or missing field.
    """
    if not isinstance(doc, dict):
        raise CamrangeError(f"{source}: a camera file must be a JSON object")
    fmt = doc.get("format", FORMAT)
    if fmt != FORMAT:
        raise CamrangeError(f"{source}: format must be {FORMAT!r}, got {fmt!r}")
    allowed = {"format", "model", "intrinsics", "pose", "uncertainty", "class_heights_m"}
    unknown = sorted(set(doc) - allowed)
    if unknown:
        raise CamrangeError(f"{source}: unknown field {unknown[0]!r}")
    for key in ("model", "intrinsics", "pose"):
        if key not in doc:
            raise CamrangeError(f"{source}: {key} is missing")
    name = doc["model"]
    if name not in CAMERA_MODELS:
        choices = ", ".join(CAMERA_MODELS)
        raise CamrangeError(f"{source}: model must be one of {choices}, got {json.dumps(name)}")
    model = _build(CAMERA_MODELS[name], f"{source}: intrinsics", doc["intrinsics"])
    pose = _build(Pose, f"{source}: pose", doc["pose"])
    uncertainty = _build(PoseUncertainty, f"{source}: uncertainty", doc.get("uncertainty", {}))
    heights: dict[str, tuple[float, float]] = {}
    raw = doc.get("class_heights_m", {})
    if not isinstance(raw, dict):
        raise CamrangeError(f"{source}: class_heights_m must be an object of name -> [mean_m, sd_m]")
    for cls_name, value in raw.items():
        where = f"{source}: class_heights_m.{cls_name}"
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise CamrangeError(f"{where} must be [mean_m, sd_m], got {json.dumps(value)}")
        mean, sd = (_number(where, v) for v in value)
        if mean <= 0 or sd < 0:
            raise CamrangeError(f"{where} needs mean_m > 0 and sd_m >= 0, got {json.dumps(value)}")
        heights[str(cls_name)] = (float(mean), float(sd))
    return Camera(model, pose, uncertainty, heights)


def camera_to_dict(camera: Camera) -> dict[str, Any]:
    """The camera-file document of *camera* (inverse of :func:`camera_from_dict`)."""
    doc: dict[str, Any] = {
        "format": FORMAT,
        "model": model_name(camera.model),
        "intrinsics": dataclasses.asdict(camera.model),  # type: ignore[call-overload]
        "pose": dataclasses.asdict(camera.pose),
        "uncertainty": dataclasses.asdict(camera.uncertainty),
    }
    if camera.class_heights_m:
        doc["class_heights_m"] = {k: list(v) for k, v in camera.class_heights_m.items()}
    return doc


def load_camera(path: str | Path, pose: Pose | None = None) -> Camera:
    """Read a camera file: camrange JSON, or an OpenCV calibration (:func:`read_camera_file`).

    Parameters
    ----------
    path : str or Path
    pose : Pose, optional
        Pose for formats that hold none (OpenCV YAML); overrides nothing in JSON.

    Raises
    ------
    CamrangeError
        Unreadable file, invalid JSON, or an invalid field (named): a number
        beyond a float's range (``"width": 1000...000`` of thousands of digits)
        is an out-of-range field, its digits counted; a key given twice is
        named by its field (``intrinsics.fx``). An OpenCV calibration without
        *pose*.
    """
    path = Path(path)
    loaded = read_camera_file(path)
    if isinstance(loaded, Camera):
        return loaded
    if pose is None:  # a made-up height would make every ground-plane distance wrong
        raise CamrangeError(
            f"{path}: an OpenCV calibration holds no pose (camera height, pitch): make a camera "
            f"file with 'camrange camera from-opencv {path} --height-m H [--pitch-deg P] -o camera.json'"
        )
    return Camera(loaded, pose)


#: Suffixes of an OpenCV ``FileStorage`` calibration (intrinsics, no pose). YAML and XML are
#: read as one by their suffix alone; a ``.json`` file is one when it holds an opencv-matrix
#: (:func:`read_camera_file`), a camera file otherwise.
OPENCV_SUFFIXES = frozenset({".yml", ".yaml", ".xml", ".json"})
_YAML_XML_SUFFIXES = OPENCV_SUFFIXES - {".json"}

#: What marks a JSON document as OpenCV's: the ``type_id`` FileStorage writes for every matrix.
_OPENCV_MATRIX = re.compile(r'"type_id"\s*:\s*"opencv-matrix"')
#: What OpenCV's JSON writer writes and JSON has not: comments, and a NaN or an infinity.
_OPENCV_JSON_EXTRAS = re.compile(r"//|[+-]?\.(?:nan|inf)", re.IGNORECASE)
#: What a JSON calibration that OpenCV's reader refuses is, where JSON cannot say where it goes wrong.
_NOT_OPENCV_JSON = "not an OpenCV FileStorage file (JSON that OpenCV cannot read)"


def _is_opencv(path: Path, text: str) -> bool:
    """Whether *path* is an OpenCV YAML or XML calibration: by its suffix, else (a pipe has none) by its text.

    A JSON object (text that begins with ``{``, or a ``.json`` file) is told
    by its contents (:func:`_json_document`); other text is read as OpenCV's (a
    YAML file written by hand may have no ``%YAML`` header).
    """
    suffix = path.suffix.lower()
    if suffix in OPENCV_SUFFIXES:
        return suffix != ".json"
    return not text.lstrip().startswith("{")


def _says_opencv(path: Path, text: str) -> bool:
    """Whether *path*'s suffix or the start of its *text* (``%YAML``, ``<``) says it is an OpenCV file."""
    return path.suffix.lower() in _YAML_XML_SUFFIXES or text.lstrip().startswith(("%YAML", "<"))


def _json_document(text: str, path: Path) -> tuple[Any, str | None]:
    """The parsed JSON *text* (:func:`~camrange.textfiles.loads_json`), or None and why JSON refuses it.

    OpenCV's JSON writer writes what JSON has not (``.Nan``, ``.Inf``, ``//``
    comments): text that JSON refuses but that holds an opencv-matrix is left
    to OpenCV's reader, the refusal kept for a file OpenCV refuses too (with
    JSON's line, unless JSON stopped at one of those, which OpenCV reads).

    Raises
    ------
    CamrangeError
        Not valid JSON (and no opencv-matrix in it); a key given twice, named
        by its field.
    """
    try:
        # a field of 5000 digits (or 1e999) is kept, to be named by its field's bounds; a key given twice
        # is refused, named by its field
        return loads_json(text, str(path), long_numbers="keep"), None
    except json.JSONDecodeError as exc:
        refused = f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})"
        if not _OPENCV_MATRIX.search(text):
            raise CamrangeError(refused) from exc
        if _OPENCV_JSON_EXTRAS.match(text, exc.pos):  # OpenCV's own: where it goes wrong is not known
            refused = f"{path}: {_NOT_OPENCV_JSON}"
        return None, refused
    except RecursionError:  # nesting deeper than Python's parser goes
        raise CamrangeError(f"{path}: JSON nested too deeply to be a camera file") from None


def _is_opencv_json(doc: Any) -> bool:
    """Whether the parsed JSON *doc* is an OpenCV calibration rather than a camera file.

    One whose top level holds an opencv-matrix (``{"type_id": "opencv-matrix",
    "rows": 3, ...}``) and neither of a camera file's ``format`` and
    ``intrinsics``: a camera file with a stray field is told of it as such.
    """
    if not isinstance(doc, dict) or "format" in doc or "intrinsics" in doc:
        return False
    return any(isinstance(value, dict) and value.get("type_id") == "opencv-matrix" for value in doc.values())


def _opencv_json_pinhole(text: str, path: Path, warnings: list[str] | None, not_json: str | None) -> Pinhole:
    """:func:`read_opencv_yaml` of OpenCV JSON *text*; *not_json*: why JSON refuses it, if it does."""
    refused = not_json or f"{path}: {_NOT_OPENCV_JSON}"
    return _opencv_pinhole(text.lstrip(), path, warnings, refused=refused)  # OpenCV's JSON begins with {


def read_camera_file(path: str | Path, warnings: list[str] | None = None) -> Camera | Pinhole:
    """The camera of a camera file, or the intrinsics of an OpenCV calibration (which holds no pose).

    The file is read once, to its end: a FIFO (``mkfifo``, or bash's
    ``<(cat cam.yml)``) is read as a regular file is. It is an OpenCV
    calibration (:func:`read_opencv_yaml`) when its name ends in ``.yml``,
    ``.yaml`` or ``.xml``, or when its name says neither that nor ``.json``
    (bash names a pipe ``/dev/fd/63``) and its text is not a JSON object (does
    not begin with ``{``): a YAML file written by hand without OpenCV's
    ``%YAML:1.0`` header too. A JSON object (a ``.json`` file, or a pipe's
    text that begins with ``{``) is an OpenCV calibration when it holds an
    opencv-matrix at its top level (``"camera_matrix": {"type_id":
    "opencv-matrix", ...}``, as ``cv2.FileStorage`` writes a ``.json`` file)
    and neither ``format`` nor ``intrinsics``; a camera file (camrange JSON)
    otherwise. A file of neither kind, named neither way (a KITTI calib given
    as a camera file), is refused as neither.

    Parameters
    ----------
    path : str or Path
    warnings : list of str, optional
        Receives what :func:`read_opencv_yaml` drops from an OpenCV file.

    Raises
    ------
    CamrangeError
        As :func:`load_camera` and :func:`read_opencv_yaml`.
    """
    return read_camera_file_and_format(path, warnings)[0]


def read_camera_file_and_format(
    path: str | Path, warnings: list[str] | None = None
) -> tuple[Camera | Pinhole, str]:
    """:func:`read_camera_file`, and the format of the file, from the one reading (a FIFO has one).

    Returns
    -------
    loaded : Camera or Pinhole
        As :func:`read_camera_file`.
    format : str
        :data:`FORMAT` for a camera file; for an OpenCV calibration the syntax
        ``cv2.FileStorage`` read, by the text's first character, as it tells
        them apart: ``"opencv-xml"`` (``<``), ``"opencv-json"`` (``{``), else
        ``"opencv-yaml"``. Its suffix says the same for any file OpenCV wrote.
    """
    path = Path(path)
    text = read_text(path, "camera file")
    if _is_opencv(path, text):
        model = _opencv_pinhole(text, path, warnings, guessed=not _says_opencv(path, text))
        return model, _OPENCV_FORMATS.get(text.lstrip()[:1], "opencv-yaml")
    doc, not_json = _json_document(text, path)
    if not_json is not None or _is_opencv_json(doc):
        return _opencv_json_pinhole(text, path, warnings, not_json), "opencv-json"
    return camera_from_dict(doc, str(path)), FORMAT


#: An OpenCV calibration's format, as ``camrange camera show`` says it, by its text's first character.
_OPENCV_FORMATS = {"<": "opencv-xml", "{": "opencv-json"}


def load_camera_model(path: str | Path, warnings: list[str] | None = None) -> CameraModel:
    """The camera model (intrinsics) of a camera file or an OpenCV calibration, without a pose.

    For uses that need no pose (reprojection): an OpenCV file is enough;
    *warnings* receives what :func:`read_opencv_yaml` drops from one.
    """
    loaded = read_camera_file(path, warnings)
    return loaded.model if isinstance(loaded, Camera) else loaded


def save_camera(camera: Camera, path: str | Path) -> Path:
    """Write *camera* as a camera file (JSON); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(camera_to_dict(camera), indent=2) + "\n", encoding="utf-8")
    return path


def _matrix_type(fs: Any, name: str) -> str:
    """The ``dt`` of matrix *name* of an open ``cv2.FileStorage`` (``d``: float64), as written."""
    return str(fs.getNode(name).getNode("dt").string())


def _yaml_matrix(fs: Any, name: str, path: Path) -> np.ndarray | None:
    """Matrix *name* of an open ``cv2.FileStorage``; None when absent, one line when malformed."""
    import cv2

    try:
        return fs.getNode(name).mat()
    except cv2.error:  # e.g. rows x cols that its data does not fill
        raise CamrangeError(f"{path}: {name} is not a well-formed opencv-matrix") from None


#: The largest column shift (px) across the image that dropping a camera matrix's skew may
#: cause: the detector's box-edge error (:class:`PoseUncertainty` ``box_px``). Beyond, refused.
MAX_SKEW_SHIFT_PX = 1.0


def read_opencv_yaml(path: str | Path, warnings: list[str] | None = None) -> Pinhole:
    """Read a :class:`Pinhole` from an OpenCV calibration file: YAML, XML or JSON.

    The file holds ``camera_matrix``, ``distortion_coefficients``, ``image_width``
    and ``image_height``, as OpenCV's calibration sample writes them. Each of
    ``cv2.FileStorage``'s formats is read the same way, with the same checks;
    a JSON file (a ``.json`` one, or a pipe's text that begins with ``{``)
    that holds no opencv-matrix but a camera file's ``format`` or
    ``intrinsics`` is refused as a camera file, which needs no conversion.

    Parameters
    ----------
    path : str or Path
    warnings : list of str, optional
        Receives one line per value of the file that is dropped: a skew
        ``camera_matrix[0, 1]`` moving columns by at most
        :data:`MAX_SKEW_SHIFT_PX` (the pinhole model has none; OpenCV's
        calibration never fits one). The CLI prints them as warnings.

    Raises
    ------
    CamrangeError
        Unreadable or malformed file; a key given twice in one map (FileStorage
        reads the first copy), named by its field (``camera_matrix.data``); a
        camera matrix that is not ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]``
        with finite entries (a ``camera_matrix[2, 2]`` other than 1 is refused,
        not guessed at: OpenCV uses ``fx, fy, cx, cy`` as written, a homogeneous
        K would be divided by it); a skew that moves columns by more than
        :data:`MAX_SKEW_SHIFT_PX`. A matrix of a ``dt`` other than ``d`` or
        ``f`` (floats) whose numbers OpenCV does not read as written
        (``dt: u`` saturates 500 at 255, ``dt: i`` rounds 319.5 to 320): an
        int32 K of whole pixels is read. An ``image_width`` or
        ``image_height`` of 0 is out of range, as a negative one is; a missing
        one is said missing. A number is said as a camera file (JSON)
        says it: an integer of 40 digits is its value (``1e+40``, where
        OpenCV's parser saturated it at 9.22337e+18), one beyond a float's
        range (``1e999``, 400 digits) is out of range, said as written. An
        integer of those fields written with a leading 0 or in hexadecimal
        (``image_width: 0640``, which OpenCV reads as octal 416; ``0x1e0``) is
        refused as written, with the decimal number to write. The numbers
        checked as written are those of the top-level nodes read, not those
        of a map of the same name nested in the file. JSON that is no
        object, or a camera file's (its ``format`` or ``intrinsics``); JSON
        that OpenCV cannot read either (``not valid JSON``, with its line).
    """
    path = Path(path)
    text = read_text(path, "camera file")
    if _is_opencv(path, text):
        return _opencv_pinhole(text, path, warnings)
    doc, not_json = _json_document(text, path)
    if not_json is None and not isinstance(doc, dict):  # FileStorage's JSON is an object
        raise CamrangeError(f"{path}: an OpenCV calibration is a JSON object (with a camera_matrix)")
    if isinstance(doc, dict) and ("format" in doc or "intrinsics" in doc):  # not _is_opencv_json(doc)
        raise CamrangeError(f"{path}: a camrange camera file, not an OpenCV calibration: needs no conversion")
    return _opencv_json_pinhole(text, path, warnings, not_json)


def _refuse_non_decimal(written: dict[str, list[str]], path: Path) -> None:
    """Refuse a number camrange reads from an OpenCV file written with a leading 0 or in hexadecimal.

    OpenCV reads ``image_width: 0640`` as 416 and ``0x1e0`` as 480 without a
    word, in YAML, XML and its JSON alike (a camera file, JSON, refuses both): ``image_width``,
    ``image_height`` and the data of ``camera_matrix`` and
    ``distortion_coefficients`` are checked, as *written* (:func:`written_nodes`:
    the top-level nodes, not a map's of the same name); other fields are not
    read by camrange. A float (``0320.5``) is decimal to OpenCV too.
    """
    for name, tokens in written.items():
        for i, token in enumerate(tokens):
            if name in READ_SCALARS:
                where = name
            elif name == "camera_matrix":
                where = f"{name}[{i // 3}, {i % 3}]" if len(tokens) == 9 else f"{name}.data[{i}]"
            else:
                where = f"{name}[{i}]"
            reading = non_decimal(token)
            if reading is not None:
                raise CamrangeError(f"{path}: {where} is written {shown_cell(token)}, {reading}")


#: Sequences of at most this many items are walked whatever they hold (a hand-written
#: ``[1, {b: 2, b: 3}]``); longer ones only when their first or last item holds maps.
_WALKED_ITEMS = 256


def _holds_maps(seq: Any) -> bool:
    """Whether a sequence node may hold maps: a short one, or one whose first or last item does.

    FileStorage writes a vector of one type: numbers (a ``vector<Point2f>``),
    sequences of numbers (a ``vector<KeyPoint>``) or maps (a ``vector<Mat>``).
    A long one is told by its first and last items (by their first items,
    down): ``at(i)`` walks the sequence from its start, so visiting every item
    of a long list of numbers took quadratic time.
    """
    n = seq.size()
    if n <= _WALKED_ITEMS:
        return n > 0
    for item in (seq.at(0), seq.at(n - 1)):
        while item.isSeq() and item.size() > 0:
            item = item.at(0)
        if item.isMap():
            return True
    return False


#: Files of at most this many keys are walked through FileStorage whatever their text says (a
#: walk of a few milliseconds); larger ones only when their text shows a repeat (:func:`key_census`).
_WALKED_KEYS = 1000


def _repeated_field(fs: Any, text: str | None = None) -> str | None:
    """The first key given twice in one map of an open ``cv2.FileStorage``, by its field; None if none.

    Sequences that hold no maps (:func:`_holds_maps`) are not walked, nor an
    opencv-matrix's ``data``: their numbers have no keys. With the file's
    *text*, its :func:`key_census` decides first, in linear time: a file of
    more than :data:`_WALKED_KEYS` keys whose text holds no repeat is not
    walked (``getNode`` and ``at`` step over the keys and items before the
    one they reach: 40,000 top-level keys took 3.7 s, a list of 20,000 maps
    1.8 s); one whose text holds a repeat the short walk does not reach (a
    map in the middle of a long list) is walked through every sequence.
    """
    census = key_census(text) if text is not None else None
    if census is not None and census.complete and not census.repeated and census.keys > _WALKED_KEYS:
        return None
    found = _walk_for_repeats(fs, _holds_maps)
    if found is None and census is not None and census.repeated:
        found = _walk_for_repeats(fs, lambda seq: seq.size() > 0)
    return found


def _walk_for_repeats(fs: Any, walked: Callable[[Any], bool]) -> str | None:
    """The first key given twice in one map of *fs*, walking the sequences *walked* says; None if none."""
    stack: list[tuple[Any, str]] = [(fs.root(), "")]
    while stack:
        node, field = stack.pop()
        if node.isMap():
            keys = list(node.keys())
            seen: set[str] = set()
            for key in keys:
                if key in seen:
                    return field_name(field, key)
                seen.add(key)
            matrix = "dt" in seen  # an opencv-matrix
            children = [key for key in keys if not (matrix and key == "data")]
            stack.extend((node.getNode(key), field_name(field, key)) for key in reversed(children))
        elif node.isSeq() and walked(node):
            stack.extend((node.at(i), field_name(field, i)) for i in reversed(range(node.size())))
    return None


#: What an opencv-matrix's ``dt`` holds, for a message (``d`` and ``f``, floats, are read as always).
_MATRIX_TYPES = {
    "u": "8-bit unsigned integers",
    "c": "8-bit integers",
    "w": "16-bit unsigned integers",
    "s": "16-bit integers",
    "i": "32-bit integers",
    "n": "32-bit unsigned integers",
    "I": "64-bit integers",
    "U": "64-bit unsigned integers",
    "h": "16-bit floats",
    "b": "booleans",
}

#: The values an integer ``dt`` saturates at (``dt: u`` reads 500 as 255): where a matrix's numbers
#: are not found in its text, an entry at one of them may not be the number written. An unsigned
#: type's 0 is left out (a camera matrix is mostly 0s), as a float16's finite values are.
_SATURATED = {
    "u": (255,),
    "c": (-128, 127),
    "w": (65535,),
    "s": (-32768, 32767),
    "i": (-(2**31), 2**31 - 1),
    "n": (2**32 - 1,),
    "I": (-(2**63), 2**63 - 1),
    "U": (2**64 - 1,),
    "h": (-math.inf, math.inf),
}


def _refuse_misread(values: np.ndarray, dt: str, written: list[str] | None, path: Path, name: str) -> None:
    """Refuse an entry of matrix *name* that its type *dt* does not hold as *written*.

    OpenCV reads a matrix's data into its declared type, in silence: ``dt: u``
    (8-bit) saturates 500 at 255, ``dt: i`` rounds 319.5 to 320. A float
    matrix (``d``, ``f``; OpenCV writes ``d`` for ``calibrateCamera``'s) is read
    as before. Of another type each entry must be read as the number written
    (an int32 K of whole pixels, as numpy's integers write it, is read). Where
    its numbers are not found in the text, an entry at the type's limit
    (:data:`_SATURATED`: 255 for ``u``), which is how saturation shows, is
    refused, and a ``dt`` camrange has no limits for (``b``); the rest is read
    (a rounding cannot be seen there).
    """
    if dt in ("d", "f"):
        return
    holds = f"dt {dt!r}" + (f": {_MATRIX_TYPES[dt]}" if dt in _MATRIX_TYPES else "")
    if written is None or len(written) != values.size:  # not found in the text (a file's own syntax)
        bounds = _SATURATED.get(dt)
        for flat, value in enumerate(values.ravel()):
            if bounds is None or value in bounds:  # a type camrange does not know, or a saturated value
                if bounds is None:  # a bool's 1 or 0 is no number written (500 is read as 1)
                    raise CamrangeError(
                        f"{path}: {name} has {holds}, which may not hold its values as written; "
                        "write the matrix with dt: d"
                    )
                at = ", ".join(str(int(i)) for i in np.unravel_index(flat, values.shape))
                raise CamrangeError(
                    f"{path}: {name}[{at}] is read by OpenCV as {_shown_entry(value)}, the limit of {holds}, "
                    "which may not be the number written; write the matrix with dt: d"
                )
        return  # each entry short of the type's limits: read as written but for rounding, as OpenCV reads it
    for flat, (value, token) in enumerate(zip(values.ravel(), written, strict=True)):
        meant, read = written_value(token), float(value)
        if meant is None or read == meant or (math.isnan(read) and math.isnan(meant)):
            continue  # no number: OpenCV read it as what it is
        at = ", ".join(str(int(i)) for i in np.unravel_index(flat, values.shape))
        if values.dtype.kind in "iu" and with_long_integers_as_floats(token) != token:
            # read by camrange as a float: OpenCV's strtoll of 41 digits gives -1 in a dt: i
            reading = f"which dt {dt!r} does not hold ({_MATRIX_TYPES[dt]})"
        else:
            reading = f"which OpenCV reads as {_shown_entry(value)} ({holds})"
        raise CamrangeError(
            f"{path}: {name}[{at}] is written {shown_cell(token)}, {reading}; write the matrix with dt: d"
        )


def _shown_entry(value: Any) -> str:
    """A matrix entry as read: an integer type's as an integer (a bool's as 0 or 1), a float's with :g."""
    return str(int(value)) if np.asarray(value).dtype.kind in "biu" else f"{float(value):g}"


def _refuse_not_as_written(
    fs: Any, values: np.ndarray, written: dict[str, list[str]], path: Path, name: str
) -> None:
    """Refuse an entry of matrix *name* of an open ``cv2.FileStorage`` that is not read as *written*."""
    _refuse_misread(values, _matrix_type(fs, name), written.get(name), path, name)
    _refuse_overflow(values, written.get(name), path, name)


def _refuse_overflow(values: np.ndarray, written: list[str] | None, path: Path, name: str) -> None:
    """Refuse an entry of matrix *name* that is inf or 0 because the number *written* is beyond a float.

    OpenCV reads ``1e999`` or 400 digits as inf, and ``1e-400`` as 0: each is
    said as written, as camera files say it (``camera_matrix[0, 0] is out of
    range, got 1e999``, ``... is too small to be told from 0, got 1e-400``);
    ``.inf`` is left to be refused as not finite.
    """
    if written is None or len(written) != values.size:
        return
    if np.all(np.isfinite(values)) and np.all(values != 0):
        return
    for flat, (value, token) in enumerate(zip(values.ravel(), written, strict=True)):
        if math.isinf(value) and any(c.isdigit() for c in token):
            said = "is out of range"
        elif value == 0 and is_plain_number(token) and underflows(token):
            said = "is too small to be told from 0"
        else:
            continue
        at = ", ".join(str(int(i)) for i in np.unravel_index(flat, values.shape))
        raise CamrangeError(f"{path}: {name}[{at}] {said}, got {written_number(token)}")


#: What a file named neither way (a pipe) is refused as when it is no JSON object and no
#: OpenCV calibration either.
_NEITHER = (
    "neither a camera file (a JSON object) nor an OpenCV calibration (YAML or XML with a camera_matrix)"
)


def _opencv_pinhole(
    text: str, path: Path, warnings: list[str] | None, guessed: bool = False, refused: str | None = None
) -> Pinhole:
    """:func:`read_opencv_yaml` of the file's *text*, read once (:func:`read_text`).

    A byte-order mark, which FileStorage refuses, is dropped there. *guessed*:
    neither the name nor the text says OpenCV (only that it is no JSON object);
    a file that OpenCV cannot read, or that holds no ``camera_matrix``, is then
    refused as neither kind of camera file. *refused*: the message for a file
    FileStorage cannot read, if not the YAML/XML one (JSON's).
    """
    import cv2

    written = written_nodes(text)
    _refuse_non_decimal(written, path)  # before parsing: OpenCV refuses '0980' with the whole file
    try:
        storage = with_long_integers_as_floats(text)
        fs = cv2.FileStorage(storage, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
    except (cv2.error, SystemError) as exc:  # an empty or malformed file: SystemError from the binding
        if guessed:
            raise CamrangeError(f"{path}: {'empty, ' if not text.strip() else ''}{_NEITHER}") from None
        if refused is not None:
            raise CamrangeError(refused) from None
        raise CamrangeError(f"{path}: not an OpenCV FileStorage file (empty or malformed YAML/XML)") from exc
    try:
        if not fs.isOpened():
            raise CamrangeError(f"{path}: not an OpenCV FileStorage file")
        if guessed and not (fs.root().isMap() and "camera_matrix" in fs.root().keys()):
            raise CamrangeError(f"{path}: {_NEITHER}")
        # FileStorage reads the first of a key given twice: which is meant?
        repeated = _repeated_field(fs, text)
        if repeated is not None:
            raise CamrangeError(f"{path}: {repeated} is given more than once")
        k = _yaml_matrix(fs, "camera_matrix", path)
        if k is None or k.shape != (3, 3):
            raise CamrangeError(f"{path}: camera_matrix is missing or not 3x3")
        _refuse_not_as_written(fs, k, written, path, "camera_matrix")
        d = _yaml_matrix(fs, "distortion_coefficients", path)
        dist = np.zeros(5) if d is None else np.asarray(d, dtype=np.float64).ravel()
        if dist.size not in (4, 5, 8, 12, 14):
            raise CamrangeError(f"{path}: distortion_coefficients has {dist.size} values")
        if d is not None:
            _refuse_not_as_written(fs, d.ravel(), written, path, "distortion_coefficients")
        if dist.size > 5 and np.any(dist[5:] != 0):
            raise CamrangeError(f"{path}: rational/thin-prism distortion (k4..) is not supported")
        dist = np.pad(dist[:5], (0, 5 - min(dist.size, 5)))
        sizes = [fs.getNode(name) for name in READ_SCALARS]
        if any(node.empty() for node in sizes):  # not 0: 'image_width: 0' is said as a negative one is
            raise CamrangeError(f"{path}: image_width / image_height are missing")
        for name, node in zip(READ_SCALARS, sizes, strict=True):
            _refuse_no_number(node, name, written, path)
        width, height = (node.real() for node in sizes)
    finally:
        fs.release()
    for name, value in zip(READ_SCALARS, (width, height), strict=True):
        if not 0 < value <= MAX_IMAGE_SIDE_PX:  # inf for 1e999, 2^63 for 5000 digits: say what was written
            shown = _yaml_written(written, name, value)
            raise CamrangeError(f"{path}: {name} must be from 1 to {MAX_IMAGE_SIDE_PX} px, got {shown}")
        if not float(value).is_integer():
            raise CamrangeError(f"{path}: {name} must be a whole number of pixels, got {value:g}")
    model = _pinhole_of_matrix(
        np.asarray(k, dtype=np.float64), dist, int(width), int(height), path, "camera_matrix"
    )
    _drop_skew(np.asarray(k, dtype=np.float64), model, path, "camera_matrix", warnings)
    return model


def _refuse_no_number(node: Any, name: str, written: dict[str, list[str]], path: Path) -> None:
    """Refuse a size node that holds no number: OpenCV's ``real()`` of it is 1.8e308 (or 1 for ``true``).

    Raises
    ------
    CamrangeError
        ``image_width must be a whole number of pixels, got the text '640'``
        (``image_width: "640"``), ``got nothing`` (an empty XML element),
        ``got a list`` (``[640]``, ``<image_width>640 480</image_width>``),
        ``got a map``, or ``got true`` (JSON, which OpenCV reads as 1).
    """
    if node.isString():
        what = f"the text {shown_cell(node.string())}"
    elif node.isNone():
        what = "nothing"
    elif node.isSeq():
        what = "a list"
    elif node.isMap():
        what = "a map"
    elif node.isInt() or node.isReal():
        token = written.get(name)
        if not token or written_value(token[0]) is not None or token[0][:1] in "+-.0123456789":
            return  # a number (one OpenCV reads otherwise is said by the checks as written)
        what = shown_cell(token[0]).strip("'")  # JSON's true and false, which OpenCV reads as 1 and 0
    else:
        what = "no number"
    raise CamrangeError(f"{path}: {name} must be a whole number of pixels, got {what}")


def _yaml_written(written: dict[str, list[str]], name: str, value: float) -> str:
    """Scalar *name* as *written* in an OpenCV file (:func:`written_number`), else *value*."""
    token = written.get(name)
    return written_number(token[0]) if token else f"{value:g}"


def _pinhole_of_matrix(
    k: np.ndarray, dist: np.ndarray, width: int, height: int, path: Path, name: str
) -> Pinhole:
    """The pinhole camera of an intrinsic matrix *k* (3x3) checked as the pinhole model needs it.

    Raises
    ------
    CamrangeError
        A non-finite entry, entries below the diagonal, ``k[2, 2]`` other than 1 (not
        guessed at: OpenCV uses fx, fy, cx, cy as written, a homogeneous K would be
        divided by it), or a value the model refuses; named ``path: name[i, j]``.
    """
    for (i, j), value in np.ndenumerate(k):
        if not math.isfinite(value):
            raise CamrangeError(f"{path}: {name}[{i}, {j}] must be finite, got {value}")
    below = (k[1, 0], k[2, 0], k[2, 1])
    if any(below):
        raise CamrangeError(
            f"{path}: {name}[1, 0], [2, 0] and [2, 1] must be 0 in an intrinsic matrix, "
            f"got {', '.join(f'{v:g}' for v in below)}"
        )
    if abs(k[2, 2] - 1.0) > 1e-6:
        why = (  # a KITTI calib is not read by OpenCV: say what holds there
            "a KITTI projection matrix has 1 there; a scaled one would have to be divided by it"
            if name in ("P0", "P1", "P2", "P3")
            else "OpenCV takes fx, fy, cx, cy as written, a homogeneous K would be divided by it"
        )
        raise CamrangeError(
            f"{path}: {name}[2, 2] must be 1, got {k[2, 2]:g} ({why}: write the matrix with 1 there)"
        )
    try:
        return Pinhole.from_matrix(k, dist, width, height)
    except ValueError as exc:
        raise CamrangeError(f"{path}: {exc}") from exc


def _drop_skew(k: np.ndarray, model: Pinhole, path: Path, name: str, warnings: list[str] | None) -> None:
    """Refuse a skew ``k[0, 1]`` moving columns more than :data:`MAX_SKEW_SHIFT_PX`; say a smaller one."""
    skew = float(k[0, 1])
    if not skew:
        return
    # dropping it moves pixel (u, v) to u - skew * (v - cy) / fy
    shift = abs(skew) * max(abs(model.cy + 0.5), abs(model.height - 0.5 - model.cy)) / model.fy
    if shift > MAX_SKEW_SHIFT_PX:
        raise CamrangeError(
            f"{path}: {name}[0, 1] (skew) is {skew:g}, which moves columns by up to "
            f"{shift:.3g} px: camrange's pinhole model has none (calibrate without skew, as OpenCV does)"
        )
    if warnings is not None:
        warnings.append(
            f"{path}: {name}[0, 1] (skew) {skew:g} dropped: the pinhole model has none "
            f"(columns move by up to {shift:.2g} px)"
        )


#: The farthest (m) a KITTI calib's camera centre may be from camera 0 (KITTI's P2: 0.06 m,
#: P3: 0.54 m; a camera of the same rig). Beyond, the file is refused (a corrupt translation).
MAX_CAMERA_OFFSET_M = 1000.0


def read_kitti_calib(
    path: str | Path, width: int, height: int, matrix: str = "P2", warnings: list[str] | None = None
) -> tuple[Pinhole, np.ndarray]:
    """Read a KITTI ``calib`` file's projection matrix (P2: left colour camera).

    Parameters
    ----------
    path : str or Path
    width, height : int
        Image size (px); KITTI calib files do not hold it (frames are ~1242x375).
    matrix : str
        Which matrix (``P0``..``P3``).
    warnings : list of str, optional
        Receives a line for a small skew dropped, as :func:`read_opencv_yaml` does.

    Returns
    -------
    Pinhole
        Rectified intrinsics (no distortion).
    numpy.ndarray, shape (3,)
        Position of that camera's centre in the rectified camera-0 frame (m),
        from ``P = K [I | t]``: ``-K^-1 p4``. Needed to measure distances from
        camera 2 rather than camera 0.

    Raises
    ------
    CamrangeError
        A missing, repeated or malformed line (a *matrix* given twice is refused,
        not read from its first line), or a left 3x3 that is no intrinsic matrix as
        :func:`read_opencv_yaml` checks it (``P2[2, 2]`` must be 1, as in KITTI's
        rectified projections; a skew is dropped or refused the same way), or
        a camera centre more than :data:`MAX_CAMERA_OFFSET_M` from camera 0.
    """
    path = Path(path)
    found: list[tuple[int, str]] = []  # (line number, values) of each "P2:" line
    for number, line in enumerate(read_text(path, "KITTI calib").splitlines(), start=1):
        key, _, rest = line.partition(":")
        if key.strip() == matrix:
            found.append((number, rest))
    if not found:
        raise CamrangeError(f"{path}: no {matrix} line")
    if len(found) > 1:  # which one is meant? (the first was used in silence)
        numbers = [str(number) for number, _ in found]
        lines = ", ".join(numbers[:-1]) + " and " + numbers[-1]
        raise CamrangeError(f"{path}: {matrix} is given more than once (lines {lines})")
    tokens = found[0][1].split()
    # as tables read a cell: float() reads "4.4_85" as 4.485, and no "1.#INF" of the older MSVC runtime
    read = [read_number(t) for t in tokens]
    bad = next((t for t, v in zip(tokens, read, strict=True) if v is None), None)
    if bad is not None:
        raise CamrangeError(f"{path}: {matrix} has a non-numeric value ({shown_cell(bad)})")
    values = np.array(read, dtype=np.float64)
    if values.size != 12:
        raise CamrangeError(f"{path}: {matrix} must have 12 values, got {values.size}")
    p = values.reshape(3, 4)
    for (i, j), value in np.ndenumerate(p):  # the 4th column too: a nan there made a nan camera centre
        token = tokens[4 * i + j]
        shown = written_number(token)
        if math.isinf(value) and is_plain_number(token) and "inf" not in token.lower():
            # 1e999 or 400 digits: too large for a float, not the inf the user never wrote
            raise CamrangeError(f"{path}: {matrix}[{i}, {j}] is out of range, got {shown}")
        if value == 0 and underflows(token):  # 1e-400: not the 0 it became (read_number read it: plain)
            raise CamrangeError(f"{path}: {matrix}[{i}, {j}] is too small to be told from 0, got {shown}")
        if not math.isfinite(value):  # nan, inf, and MSVC's 1.#INF, -1.#IND, as tables refuse them
            raise CamrangeError(f"{path}: {matrix}[{i}, {j}] must be finite, got {shown}")
    k = p[:, :3]
    model = _pinhole_of_matrix(k, np.zeros(5), width, height, path, matrix)
    _drop_skew(k, model, path, matrix, warnings)
    center = -np.linalg.solve(k, p[:, 3])  # K: upper triangular, a positive diagonal: invertible
    offset_m = float(np.linalg.norm(center))
    if not offset_m <= MAX_CAMERA_OFFSET_M:  # 1e40 in P2[0, 3]: a centre 1e37 m away
        raise CamrangeError(
            f"{path}: {matrix} puts the camera centre {offset_m:.3g} m from camera 0 "
            f"(at most {MAX_CAMERA_OFFSET_M:g} m; KITTI's cameras are within 0.6 m): check its 4th column"
        )
    return model, center


def model_fields(model: CameraModel) -> dict[str, Any]:
    """The intrinsics of *model* as a plain dict (camera-file ``intrinsics``)."""
    return dataclasses.asdict(model)  # type: ignore[call-overload]
