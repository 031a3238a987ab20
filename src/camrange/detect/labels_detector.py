"""A detector that reads boxes from label files instead of running a network.

``labels:DIR`` measures distances from existing annotations or from another
tool's output. The image's own path picks the label file: ``DIR/<stem>.txt``
(YOLO txt or KITTI ``label_2``, told apart by the first line). When the source
is a COCO ``.json`` file, it is the entry whose ``file_name`` matches the image's
name (or stem); when it is a KITTI tracking label file (``label_2/SSSS.txt``,
one file per sequence, the frame number first on each line), the objects of the
frame whose number is the image's stem (``000012.png``) or the video frame's
index. Frame *i* of a video (``v.mp4#i``, *i* from 0) reads
``DIR/frame_<i:06d>.txt`` as CVAT exports a video task, else ``DIR/v_<i+1>.txt``
as Ultralytics' ``predict save_txt=True`` writes it (counting from 1); a COCO
entry matches those stems. An image without a label file has no objects;
:meth:`LabelsDetector.run_warnings` says so at the end of a run when that looks
like a mistake (no image matched, or a gap in a KITTI folder or a COCO file).
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np

from camrange.detect.detections import Detections
from camrange.detect.labels.coco import read_coco_json
from camrange.detect.labels.kitti import KITTI_CLASSES, read_kitti_label, read_kitti_tracking_label
from camrange.detect.labels.yolo import read_class_names, read_yolo_txt
from camrange.errors import CamrangeError
from camrange.paths import look
from camrange.textfiles import os_reason, read_text

__all__ = ["LabelFormat", "LabelsDetector", "sniff_label_format"]

LabelFormat = Literal["auto", "yolo", "kitti", "coco", "kitti_tracking"]
_NAMES_FILES = ("classes.txt", "obj.names", "coco.names")
#: How a video's frames name their label files (the end-of-run warning says it).
_VIDEO_NAMING = "frame_<index:06d> as CVAT exports a video or {stem}_<index+1> as Ultralytics saves it"
_VIDEO_FRAME = re.compile(r"(?P<video>.+)#(?P<index>[0-9]+)")  # a video frame's source, "v.mp4#12"


def _label_stems(source_path: str | Path) -> tuple[tuple[str, ...], str]:
    """The label-file stems of an image or a video frame, in the order tried, and the video's name.

    Examples
    --------
    >>> _label_stems("dir/000012.png"), _label_stems("dir/v.mp4#12")
    ((('000012',), ''), (('frame_000012', 'v_13'), 'v.mp4'))
    """
    name = Path(source_path).name
    frame = _VIDEO_FRAME.fullmatch(name)
    if frame is None:
        return (Path(name).stem,), ""
    index, video = int(frame["index"]), frame["video"]
    return (f"frame_{index:06d}", f"{Path(video).stem}_{index + 1}"), video  # CVAT's, Ultralytics'


def sniff_label_format(path: Path) -> Literal["yolo", "kitti"] | None:
    """Tell YOLO txt from KITTI by the first non-blank line; ``None`` for an empty file.

    Raises
    ------
    CamrangeError
        Naming the file and line when the line fits neither format.
    """
    lines = read_text(path, "label file").splitlines()  # a UTF-8 byte-order mark dropped
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) in (15, 16) and not _is_number(fields[0]):
            return "kitti"
        if len(fields) in (5, 6) and _is_number(fields[0]):  # its reader names a bad value
            return "yolo"
        raise CamrangeError(
            f"{path}:{number}: neither YOLO txt ('class cx cy w h') nor KITTI label_2 "
            f"(15 fields), got {len(fields)} fields"
        )
    return None


def _check_source(source: Path) -> bool:
    """Whether *source* is a regular file (else a folder), refusing one that cannot be looked at or into.

    A folder that can be listed but not searched (mode ``444``), or neither
    (``000``), holds no label file that could be read: refused once, rather
    than a bare ``DIR/classes.txt: Permission denied`` or each image without
    objects. One searched but not listed (``-wx``) is read: its label files
    are opened by name.

    Raises
    ------
    CamrangeError
        ``DIR: label folder or file not found``, ``cannot read label folder
        DIR: Permission denied`` (it refuses to be looked into), or ``cannot
        read label folder or file DIR: Permission denied`` (a folder on its
        way refuses it).
    """
    inside = source / _NAMES_FILES[0]  # the first file looked at in a folder
    mode, refusal = look(source)
    if refusal is not None:  # a folder on its way without search permission
        raise CamrangeError(f"cannot read label folder or file {source}: {os_reason(refusal)}") from refusal
    if mode is None:
        raise CamrangeError(f"{source}: label folder or file not found")
    try:
        if stat.S_ISDIR(mode):
            os.lstat(inside)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:
        raise CamrangeError(f"cannot read label folder {source}: {os_reason(exc)}") from exc
    return stat.S_ISREG(mode)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


class LabelsDetector:
    """Boxes from label files, matched to each image by its path.

    Parameters
    ----------
    source : str or Path
        A folder of ``<image stem>.txt`` files (a video's frames: one file
        per frame, named as the module says), a COCO JSON file, or a KITTI
        tracking label file (a sequence's ``label_2/SSSS.txt``).
    label_format : {"auto", "yolo", "kitti", "coco", "kitti_tracking"}
        ``"auto"`` sniffs each txt file (and picks COCO for a ``.json`` source,
        KITTI tracking for a ``.txt`` one).
    class_names : sequence of str, optional
        Names of YOLO class ids; default ``classes.txt``, ``obj.names`` or
        ``coco.names`` in the folder, else ``"0", "1", ...``.
    classes : sequence of str, optional
        Keep only these class names.
    confidence : float
        Drop boxes scored below this (labels without a score count as 1).
    include_dontcare : bool
        Keep KITTI ``DontCare`` regions.

    Notes
    -----
    Call it as every :class:`~camrange.detect.Detector`, ``detector(image_bgr,
    source_path)``; here *source_path* is required (the image's file path, any
    path whose stem names the label file, or a video frame's ``v.mp4#12``,
    which reads ``frame_000012.txt`` or else ``v_13.txt``) and the image
    supplies the size YOLO labels need. It counts the images without a label
    for :meth:`run_warnings`.
    """

    def __init__(
        self,
        source: str | Path,
        *,
        label_format: LabelFormat = "auto",
        class_names: Sequence[str] | None = None,
        classes: Sequence[str] | None = None,
        confidence: float = 0.0,
        include_dontcare: bool = False,
    ) -> None:
        self.source = Path(source)
        is_file = _check_source(self.source)
        self.label_format: LabelFormat = label_format
        if is_file:
            single: LabelFormat = "kitti_tracking" if self.source.suffix.lower() == ".txt" else "coco"
            if label_format not in ("auto", single):
                raise CamrangeError(
                    f"{self.source}: a single label file must be COCO JSON or a KITTI tracking label file"
                )
            self.label_format = single
        self.classes = None if classes is None else tuple(classes)
        self.confidence = float(confidence)
        self.include_dontcare = include_dontcare
        self._coco: dict[str, Detections] | None = None
        self._tracking: dict[int, Detections] | None = None
        if self.label_format == "kitti_tracking":
            frames = read_kitti_tracking_label(self.source, include_dontcare)
            self._tracking = {frame: labels.detections for frame, labels in frames.items()}
        if self.label_format == "coco":
            self._coco = read_coco_json(self.source)
            self._coco_stems = {Path(k).stem: v for k, v in self._coco.items()}
        self.class_names = tuple(class_names) if class_names is not None else self._names_file()
        if self.class_names is None and (self._kitti_folder() or self._tracking is not None):  # fixed names
            self.class_names = KITTI_CLASSES
        # the images looked up and those without a label, for run_warnings()
        self._n_images = 0
        self._n_missing = 0
        self._first_missing = ""
        self._video = ""  # the video whose frames were looked up ("" for images)
        self._kitti_read = self.label_format in ("kitti", "kitti_tracking")
        self._n_unnumbered = 0  # images whose stem is no frame number (kitti_tracking)

    def __repr__(self) -> str:
        return f"LabelsDetector({str(self.source)!r}, label_format={self.label_format!r})"

    def _kitti_folder(self) -> bool:
        """Whether the folder's first non-empty label file is KITTI label_2 (a cheap sniff of one file)."""
        if self.label_format not in ("auto", "kitti") or not self.source.is_dir():
            return False
        if self.label_format == "kitti":
            return True
        for path in sorted(self.source.glob("*.txt")):
            try:
                kind = sniff_label_format(path)
            except CamrangeError:
                return False  # reported when that image is measured
            if kind is not None:
                return kind == "kitti"
        return False

    def _names_file(self) -> tuple[str, ...] | None:
        if not self.source.is_dir():
            return None
        for name in _NAMES_FILES:
            if (self.source / name).is_file():
                return read_class_names(self.source / name)
        found = sorted(self.source.glob("*.names"))
        return read_class_names(found[0]) if len(found) == 1 else None

    def read(self, image_bgr: np.ndarray | None, source_path: str | Path) -> Detections:
        """The labelled boxes of one image, before the class filter and threshold."""
        name = Path(source_path)
        stems, video = _label_stems(name)
        self._n_images += 1
        self._video = self._video or video
        if self._tracking is not None:
            return self._tracking_frame(name, video)
        if self._coco is not None:
            found = self._coco.get(name.name) or next(
                (self._coco_stems[s] for s in stems if s in self._coco_stems), None
            )
            if found is None:
                self._missing(" or ".join(stems) if video else name.name)
                return Detections.empty(self._any_coco_names())
            return found
        paths = [self.source / f"{stem}.txt" for stem in stems]
        path = next((p for p in paths if p.is_file()), paths[0])
        if not path.is_file():
            self._missing(" or ".join(map(str, paths)))
            return Detections.empty(self.class_names or ())
        kind = sniff_label_format(path) if self.label_format == "auto" else self.label_format
        if kind == "kitti":
            self._kitti_read = True
            return read_kitti_label(path, self.include_dontcare).detections
        if kind is None:
            return Detections.empty(KITTI_CLASSES if self.class_names is None else self.class_names)
        if image_bgr is None:
            raise CamrangeError(f"{path}: YOLO labels need the image to know its size")
        h, w = np.shape(image_bgr)[:2]
        return read_yolo_txt(path, (int(w), int(h)), self.class_names)

    def _tracking_frame(self, name: Path, video: str) -> Detections:
        """A KITTI tracking sequence's objects of one frame: numbered by the image stem or the video index."""
        frame = _VIDEO_FRAME.fullmatch(name.name)
        key = frame["index"] if frame is not None else name.stem
        if not (key.isascii() and key.isdigit()):  # '٠' (Arabic-Indic zero) was frame 0, as int() reads it
            self._n_unnumbered += 1
            self._missing(f"frame number {name.stem!r}")
            return Detections.empty(KITTI_CLASSES)
        assert self._tracking is not None
        # past 19 digits no frame of the file (at most 2^63 - 1) is meant; int() of 5000 digits
        # was a traceback (Python's 4300-digit limit)
        found = self._tracking.get(int(key)) if len(key.lstrip("0")) <= 19 else None
        return found if found is not None else Detections.empty(KITTI_CLASSES)  # a frame without objects

    def _missing(self, looked_for: str) -> None:
        self._n_missing += 1
        self._first_missing = self._first_missing or looked_for

    def run_warnings(self) -> list[str]:
        """A line to show at the end of a run when images had no label, else nothing.

        A COCO file lists every image, with or without objects, and KITTI
        writes a label file for every frame: there, any image without one is
        reported. In a YOLO folder an image without a ``.txt`` file has no
        objects (the Ultralytics convention), so only a folder where no image
        had one is (a wrong folder, or file names that do not match the images').

        Returns
        -------
        list of str
            Empty, or ``["labels:DIR: no label file for 12 of 12 images (looked
            for DIR/000000.txt); counted as images without objects"]``; the
            counts cover every image looked up since the detector was made.
            For a video's frames the line names both per-frame names of the
            first frame missed and the rule that makes them.

        Examples
        --------
        >>> import tempfile
        >>> d = Path(tempfile.mkdtemp())
        >>> detector = LabelsDetector(d)
        >>> len(detector(np.zeros((4, 4, 3), np.uint8), "a.png"))
        0
        >>> detector.run_warnings()[0].endswith("no label file for 1 of 1 images (looked for "
        ...     f"{d / 'a.txt'}); counted as images without objects")
        True
        """
        stem = Path(self._video).stem
        zero = self.source / f"{stem}_0.txt"
        if (
            self._video and self.source.is_dir() and zero.is_file()
        ):  # counted from 0: each frame reads the next's
            late = (
                f"labels:{self.source}: {zero} exists: frame i reads {stem}_<i+1>.txt (Ultralytics counts "
                "from 1), so files counted from 0 are read one frame late; name them frame_<i:06d>.txt, "
                "or from 1"
            )
            return [late, *self._missing_warnings()]
        return self._missing_warnings()

    def _missing_warnings(self) -> list[str]:
        """:meth:`run_warnings`' line about images without a label file."""
        n, total = self._n_missing, self._n_images
        if not n:
            return []
        if self._tracking is not None:
            return [
                f"labels:{self.source}: {n} of {total} images have no frame number as their name (e.g. "
                f"{self._first_missing}; a KITTI sequence names its frames 000000.png, ...); counted as "
                "images without objects"
            ]
        items = "video frames" if self._video else "images"
        # a video's frames: the naming rule, and the one file per video they no longer read
        rule = f", i.e. {_VIDEO_NAMING.format(stem=Path(self._video).stem)}" if self._video else ""
        if self._coco is not None:
            return [
                f"labels:{self.source}: no entry for {n} of {total} {items} in its 'images' (matched by "
                f"file name or stem, e.g. {self._first_missing}{rule}); counted as {items} without objects"
            ]
        if n < total and not self._kitti_read:
            return []  # YOLO: an image without objects needs no file
        whole = self.source / f"{Path(self._video).stem}.txt"
        unread = f"; {whole} is not read for a video's frames" if self._video and whole.is_file() else ""
        return [
            f"labels:{self.source}: no label file for {n} of {total} {items} (looked for "
            f"{self._first_missing}{rule}); counted as {items} without objects{unread}"
        ]

    def _any_coco_names(self) -> tuple[str, ...]:
        first = next(iter(self._coco.values()), None) if self._coco else None
        return first.class_names if first is not None else ()

    def __call__(self, image_bgr: np.ndarray, source_path: str | Path | None = None) -> Detections:
        """Boxes of the image at *source_path* (required), filtered and thresholded."""
        if source_path is None:
            raise CamrangeError("the labels detector needs each image's path to find its label file")
        found = self.read(image_bgr, source_path)
        if self.classes is not None:
            # matched as class_ids_for matches them (regardless of case where that is one class),
            # raising for an unknown one; a frame with no class names has nothing to keep
            found = found.filter_classes(self.classes if found.class_names else [])
        return found[found.confidence >= self.confidence]
