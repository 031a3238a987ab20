"""COCO JSON annotations, split per image.

Reads the *instances* format (``images``, ``annotations``, ``categories``;
``bbox`` is ``[x, y, width, height]`` in pixels) and optional per-annotation
``score`` (a results file merged with its images and categories). COCO
category ids are sparse (1..90 for the 80 COCO classes), so class ids of the
returned :class:`~camrange.detect.Detections` are positions in the sorted
category list and the names carry the meaning.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from camrange.detect.detections import Detections
from camrange.errors import CamrangeError
from camrange.textfiles import loads_json, read_text

__all__ = ["COCO_CLASSES", "read_coco_json"]

#: The 80 COCO class names in Darknet/Ultralytics order (``coco.names``); index = class id.
COCO_CLASSES: tuple[str, ...] = (
    "person",
    "bicycle",
    "car",
    "motorbike",
    "aeroplane",
    "bus",
    "train",
    "truck",
    "boat",
    "traffic light",
    "fire hydrant",
    "stop sign",
    "parking meter",
    "bench",
    "bird",
    "cat",
    "dog",
    "horse",
    "sheep",
    "cow",
    "elephant",
    "bear",
    "zebra",
    "giraffe",
    "backpack",
    "umbrella",
    "handbag",
    "tie",
    "suitcase",
    "frisbee",
    "skis",
    "snowboard",
    "sports ball",
    "kite",
    "baseball bat",
    "baseball glove",
    "skateboard",
    "surfboard",
    "tennis racket",
    "bottle",
    "wine glass",
    "cup",
    "fork",
    "knife",
    "spoon",
    "bowl",
    "banana",
    "apple",
    "sandwich",
    "orange",
    "broccoli",
    "carrot",
    "hot dog",
    "pizza",
    "donut",
    "cake",
    "chair",
    "sofa",
    "pottedplant",
    "bed",
    "diningtable",
    "toilet",
    "tvmonitor",
    "laptop",
    "mouse",
    "remote",
    "keyboard",
    "cell phone",
    "microwave",
    "oven",
    "toaster",
    "sink",
    "refrigerator",
    "book",
    "clock",
    "vase",
    "scissors",
    "teddy bear",
    "hair drier",
    "toothbrush",
)


def read_coco_json(path: str | Path) -> dict[str, Detections]:
    """Read a COCO instances JSON file into one :class:`Detections` per image.

    Parameters
    ----------
    path : str or Path
        The JSON file.

    Returns
    -------
    dict of str to Detections
        Keyed by each image's ``file_name`` (images without annotations map to
        empty detections); class names are the categories' names sorted by id.

    Raises
    ------
    CamrangeError
        Naming the file and the line (invalid JSON), the field (a number
        beyond a float's range, ``annotations[0].bbox[2] is out of range, got
        1e999``, or too small to be told from 0, ``got 1e-400``) or the
        annotation index (missing key, bad box, unknown image or category).

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.json"
    >>> _ = p.write_text(json.dumps({
    ...     "images": [{"id": 7, "file_name": "x.png"}],
    ...     "categories": [{"id": 3, "name": "car"}],
    ...     "annotations": [{"image_id": 7, "category_id": 3, "bbox": [10, 20, 30, 40]}]}))
    >>> read_coco_json(p)["x.png"].xyxy.tolist()
    [[10.0, 20.0, 40.0, 60.0]]
    """
    path = Path(path)
    text = read_text(path, "COCO JSON file")  # a UTF-8 byte-order mark dropped
    try:
        doc = loads_json(text, str(path))  # a number of 5000 digits, or 1e999, is named by its field
    except json.JSONDecodeError as exc:
        raise CamrangeError(f"{path}:{exc.lineno}: invalid JSON ({exc.msg})") from exc
    except RecursionError:  # nesting deeper than Python's parser goes
        raise CamrangeError(f"{path}: JSON nested too deeply to be COCO annotations") from None
    if not isinstance(doc, dict) or not {"images", "annotations", "categories"} <= doc.keys():
        raise CamrangeError(f"{path}: expected a COCO object with 'images', 'annotations' and 'categories'")
    try:
        categories = sorted((int(c["id"]), str(c["name"])) for c in doc["categories"])
        images = {int(im["id"]): str(im["file_name"]) for im in doc["images"]}
    except (KeyError, TypeError, ValueError) as exc:
        raise CamrangeError(f"{path}: malformed 'images' or 'categories' ({exc!r})") from exc
    names = tuple(name for _, name in categories)
    if len(set(names)) < len(names):  # one id per name: its boxes would be read as one class
        seen: dict[str, int] = {}
        for cid, name in categories:
            if name in seen:
                what = (
                    f"category {cid} is given twice"
                    if seen[name] == cid
                    else f"categories {seen[name]} and {cid} are both"
                )
                raise CamrangeError(f"{path}: {what} named {name!r}")
            seen[name] = cid
    category_index = {cid: i for i, (cid, _) in enumerate(categories)}
    per_image: dict[int, list[tuple[list[float], float, int]]] = {i: [] for i in images}
    for k, ann in enumerate(doc["annotations"]):
        box, score, cls, image_id = _parse_annotation(path, k, ann)
        if image_id not in per_image:
            raise CamrangeError(f"{path}: annotation {k}: unknown image_id {image_id}")
        if cls not in category_index:
            raise CamrangeError(f"{path}: annotation {k}: unknown category_id {cls}")
        per_image[image_id].append((box, score, category_index[cls]))
    out: dict[str, Detections] = {}
    for image_id, file_name in images.items():
        rows = per_image[image_id]
        if not rows:
            out[file_name] = Detections.empty(names)
            continue
        xywh = np.array([r[0] for r in rows], dtype=np.float64)
        xyxy = np.concatenate([xywh[:, :2], xywh[:, :2] + xywh[:, 2:]], axis=1)
        out[file_name] = Detections(
            xyxy, np.array([r[1] for r in rows]), np.array([r[2] for r in rows], np.int64), names
        )
    return out


def _parse_annotation(path: Path, k: int, ann: Any) -> tuple[list[float], float, int, int]:
    try:
        box = [float(v) for v in ann["bbox"]]
        score = float(ann.get("score", 1.0))
        cls = int(ann["category_id"])
        image_id = int(ann["image_id"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise CamrangeError(f"{path}: annotation {k}: malformed ({exc!r})") from exc
    if len(box) != 4 or not np.isfinite(box).all() or box[2] < 0 or box[3] < 0:
        raise CamrangeError(f"{path}: annotation {k}: bbox must be [x, y, w>=0, h>=0], got {box}")
    if not np.isfinite(score):
        raise CamrangeError(f"{path}: annotation {k}: non-finite score")
    if not 0.0 <= score <= 1.0:  # a probability, as COCO's results and a YOLO txt's 6th column hold
        raise CamrangeError(f"{path}: annotation {k}: score must be within [0, 1], got {score:g}")
    return box, score, cls, image_id
