"""Saving and loading rendered frames: PNG images, a range array and one JSON document.

A frame saved under stem ``S`` in a folder is five files::

    S.png            colour image, BGR 8-bit
    S.labels.png     label ids (camrange.semantic.LABEL_IDS), 8-bit grey
    S.instance.png   instance ids (0 = none, k + 1 = scene object k), 16-bit grey
    S.range_m.npy    range along each pixel's ray (m), float32 (inf = sky, NaN = void)
    S.json           the document below (format "camrange-synth/1")

Each file is written whole or not at all (a temporary name renamed over it:
:func:`camrange.outputs.write_file`), the document last: a frame with its
``.json`` is complete, and a run killed while writing one leaves at most
whole images without it, which no reader lists (they look for the ``.json``).

The JSON document (keys are stable; ``null`` stands for NaN/inf)::

    {
      "format": "camrange-synth/1",
      "kind": "street" | "corridor",
      "seed": 0,
      "position_m": [x, y],                  # camera ground position, world frame
      "camera": {...},                       # a camrange-camera/1 document
      "files": {"image": "S.png", "labels": "S.labels.png",
                "instance": "S.instance.png", "range_m": "S.range_m.npy"},
      "label_ids": {"void": 0, "sky": 1, ...},
      "scene": {...},                        # scene_to_dict: the scene, re-renderable
      "objects": [                           # one per scene object, also those not in view
        {"instance_id": 1, "class_name": "fence", "shape": "box",
         "center_m": [x, y, z], "size_m": [w, d, h], "yaw_deg": 0.0,
         "distance_m": 4.975,                # horizontal, camera centre -> nearest footprint point
         "center_distance_m": 5.0, "bearing_deg": 0.0, "nearest_m": [x, y],
         "xyxy": [u0, v0, u1, v1],           # visible pixels, Detections convention; null if unseen
         "visible_px": 12014, "truncated": false}
      ]
    }
"""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from camrange import imagefiles
from camrange.camera import camera_from_dict, camera_to_dict
from camrange.errors import CamrangeError
from camrange.outputs import write_file, write_image
from camrange.semantic import LABEL_IDS
from camrange.synth.render import Rendering
from camrange.synth.scene import Box, Corridor, Cylinder, Opening, SceneObject, Street
from camrange.synth.truth import ObjectTruth
from camrange.textfiles import loads_json, read_text

__all__ = ["FORMAT", "load_rendering", "save_rendering", "scene_from_dict", "scene_to_dict"]

FORMAT = "camrange-synth/1"


def _object_to_dict(obj: SceneObject) -> dict[str, Any]:
    doc = dataclasses.asdict(obj)
    doc["shape"] = obj.shape
    return doc


def _object_from_dict(doc: dict[str, Any]) -> SceneObject:
    doc = dict(doc)
    shape = doc.pop("shape")
    for key in ("center_m", "size_m", "color_bgr"):
        if doc.get(key) is not None:
            doc[key] = tuple(doc[key])
    if shape == "box":
        return Box(**doc)
    if shape == "cylinder":
        return Cylinder(**doc)
    raise CamrangeError(f"unknown object shape {shape!r} (expected box or cylinder)")


def scene_to_dict(scene: Street | Corridor) -> dict[str, Any]:
    """JSON-ready description of a scene (inverse of :func:`scene_from_dict`).

    Examples
    --------
    >>> scene_to_dict(Street(tile_m=1.0))
    {'kind': 'street', 'ground_texture': 'checker', 'tile_m': 1.0, 'objects': []}
    """
    objects = [_object_to_dict(o) for o in scene.objects]
    if isinstance(scene, Street):
        return {
            "kind": "street",
            "ground_texture": scene.ground_texture,
            "tile_m": scene.tile_m,
            "objects": objects,
        }
    return {
        "kind": "corridor",
        "width_m": scene.width_m,
        "height_m": scene.height_m,
        "length_m": scene.length_m,
        "doors": [dataclasses.asdict(d) for d in scene.doors],
        "windows": [dataclasses.asdict(w) for w in scene.windows],
        "objects": objects,
    }


def scene_from_dict(doc: dict[str, Any]) -> Street | Corridor:
    """Rebuild a scene from :func:`scene_to_dict`'s document.

    Raises
    ------
    CamrangeError
        On an unknown kind or shape, or invalid values.
    """
    try:
        objects = tuple(_object_from_dict(o) for o in doc.get("objects", []))
        if doc["kind"] == "street":
            return Street(objects, doc["ground_texture"], doc["tile_m"])
        if doc["kind"] == "corridor":
            return Corridor(
                doc["width_m"],
                doc["height_m"],
                doc["length_m"],
                doors=tuple(Opening(**d) for d in doc.get("doors", [])),
                windows=tuple(Opening(**w) for w in doc.get("windows", [])),
                objects=objects,
            )
    except (KeyError, TypeError, ValueError) as exc:
        raise CamrangeError(f"invalid synthetic scene description: {exc}") from exc
    raise CamrangeError(f"unknown scene kind {doc.get('kind')!r} (expected street or corridor)")


def _nan_to_none(value: Any) -> Any:
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, list):
        return [_nan_to_none(v) for v in value]
    if isinstance(value, dict):
        return {k: _nan_to_none(v) for k, v in value.items()}
    return value


def save_rendering(rendering: Rendering, out_dir: str | Path, stem: str) -> Path:
    """Write a rendering as the five files of the module docs.

    Parameters
    ----------
    rendering : Rendering
    out_dir : str or Path
        Folder (created if missing).
    stem : str
        File-name stem, e.g. ``"street_s0000"``.

    Returns
    -------
    Path
        The JSON document's path.

    Raises
    ------
    OSError
        A file could not be written, naming it (``out/s.png: No space left on
        device``); the frame's ``.json`` is then not written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "image": f"{stem}.png",
        "labels": f"{stem}.labels.png",
        "instance": f"{stem}.instance.png",
        "range_m": f"{stem}.range_m.npy",
    }
    if rendering.instance.max(initial=0) > 65535:
        raise ValueError("more than 65535 instances cannot be stored in a 16-bit PNG")
    write_image(out / files["image"], rendering.image)  # cv2.imwrite said only False on a full disk
    write_image(out / files["labels"], rendering.labels)
    write_image(out / files["instance"], rendering.instance.astype(np.uint16))
    ranges = io.BytesIO()
    np.save(ranges, rendering.range_m.astype(np.float32))
    write_file(out / files["range_m"], ranges.getvalue())
    doc = {
        "format": FORMAT,
        "kind": "street" if isinstance(rendering.scene, Street) else "corridor",
        "seed": rendering.seed,
        "position_m": list(rendering.position_m),
        "camera": camera_to_dict(rendering.camera),
        "files": files,
        "label_ids": dict(LABEL_IDS),
        "scene": scene_to_dict(rendering.scene),
        "objects": [t.to_dict() for t in rendering.objects],
    }
    path = out / f"{stem}.json"
    text = json.dumps(_nan_to_none(doc), indent=2, allow_nan=False) + "\n"
    write_file(path, text.encode("utf-8"))  # last: its frame's files are all there
    return path


def _read_image(path: Path, flags: int) -> np.ndarray:
    """The image file *path* as OpenCV decodes it; ``cannot read image F: REASON`` as svf says it."""
    return imagefiles.read_image_file(path, "image", flags, upright=False)[0]


#: The keys of a frame document that :func:`load_rendering` reads, of its ``files`` and of each object.
_DOC_KEYS = ("files", "camera", "position_m", "seed", "scene", "objects")
_FILE_KEYS = ("image", "labels", "instance", "range_m")
_OBJECT_KEYS = tuple(f.name for f in dataclasses.fields(ObjectTruth))


def _object_truth(doc: Any) -> ObjectTruth:
    """An :class:`ObjectTruth` from its document entry, other keys ignored (``TypeError``/``ValueError``)."""
    o = {key: doc[key] for key in _OBJECT_KEYS}
    o["xyxy"] = tuple(np.nan if v is None else float(v) for v in o["xyxy"])
    for key in ("center_m", "size_m", "nearest_m"):
        o[key] = tuple(o[key])
    return ObjectTruth(**o)


def _check_keys(doc: dict[str, Any], path: Path) -> None:
    """Refuse a document that lacks a key :func:`load_rendering` reads, naming it (``files.image``)."""
    bad = f"{path}: malformed {FORMAT} document"
    for key in _DOC_KEYS:
        if key not in doc:  # was a KeyError
            raise CamrangeError(f"{bad}: no {key!r}")
    files, objects = doc["files"], doc["objects"]
    if not isinstance(files, dict):
        raise CamrangeError(f"{bad}: 'files' must be an object")
    for key in _FILE_KEYS:
        if not isinstance(files.get(key), str):
            raise CamrangeError(f"{bad}: no file name 'files.{key}'")
    if not isinstance(doc["scene"], dict):
        raise CamrangeError(f"{bad}: 'scene' must be an object")
    if not isinstance(objects, list):
        raise CamrangeError(f"{bad}: 'objects' must be a list")
    for k, o in enumerate(objects):
        if not isinstance(o, dict):
            raise CamrangeError(f"{bad}: 'objects[{k}]' must be an object")
        for key in _OBJECT_KEYS:
            if key not in o:
                raise CamrangeError(f"{bad}: no 'objects[{k}].{key}'")


def load_rendering(json_path: str | Path) -> Rendering:
    """Load a frame written by :func:`save_rendering`.

    Parameters
    ----------
    json_path : str or Path
        The frame's ``.json`` document (UTF-8; a byte-order mark is accepted);
        the other files are looked up beside it.

    Returns
    -------
    Rendering
        ``range_m`` comes back as float64 from the stored float32.

    Raises
    ------
    CamrangeError
        If the document is not ``camrange-synth/1``, lacks a key (named:
        ``no 'files.image'``, ``no 'objects[2].size_m'``) or has a malformed
        value, or a file is missing; each names the document.
    """
    path = Path(json_path)
    text = read_text(path, "synthetic frame")  # UTF-8 whatever the system's encoding; a BOM is accepted
    try:
        doc = loads_json(text, str(path))  # a number of 5000 digits is named by its field
    except json.JSONDecodeError as exc:
        raise CamrangeError(f"cannot read synthetic frame {path}: {exc}") from exc
    except RecursionError:  # nesting deeper than Python's parser goes
        raise CamrangeError(f"{path}: JSON nested too deeply to be a synthetic frame") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise CamrangeError(f"{path} is not a {FORMAT} document")
    _check_keys(doc, path)
    bad = f"{path}: malformed {FORMAT} document"
    objects = []
    for k, o in enumerate(doc["objects"]):
        try:
            objects.append(_object_truth(o))
        except (TypeError, ValueError) as exc:
            raise CamrangeError(f"{bad}: objects[{k}]: {exc}") from exc
    try:
        position_m = (float(doc["position_m"][0]), float(doc["position_m"][1]))
    except (TypeError, ValueError, IndexError, KeyError) as exc:
        raise CamrangeError(f"{bad}: 'position_m' must be [x, y] in metres") from exc
    try:
        seed = int(doc["seed"])
    except (TypeError, ValueError) as exc:
        raise CamrangeError(f"{bad}: 'seed' must be a whole number") from exc
    camera = camera_from_dict(doc["camera"], str(path))
    try:
        scene = scene_from_dict(doc["scene"])
    except CamrangeError as exc:  # its message names no file
        raise CamrangeError(f"{path}: {exc}") from exc
    folder = path.parent
    files = doc["files"]
    image = _read_image(folder / files["image"], cv2.IMREAD_COLOR)
    labels = _read_image(folder / files["labels"], cv2.IMREAD_UNCHANGED)
    instance = _read_image(folder / files["instance"], cv2.IMREAD_UNCHANGED).astype(np.int32)
    range_file = folder / files["range_m"]
    try:
        range_m = np.load(range_file).astype(np.float64)
    except OSError as exc:
        raise CamrangeError(f"cannot read {range_file}: {exc}") from exc
    except (ValueError, EOFError):  # another kind of file (numpy takes it for a pickle), empty, not numbers
        raise CamrangeError(f"cannot read {range_file}: not a NumPy .npy array of ranges") from None
    return Rendering(
        image=image,
        labels=labels,
        instance=instance,
        range_m=range_m,
        objects=objects,
        camera=camera,
        position_m=position_m,
        scene=scene,
        seed=seed,
    )
