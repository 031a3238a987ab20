"""KITTI evaluation of the distance models, with the labelled 2D boxes as detections.

Two folder layouts are read (KITTI object and tracking devkits):

* object: ``image_2/FFFFFF.png``, ``label_2/FFFFFF.txt``, ``calib/FFFFFF.txt``;
* tracking: ``image_2/SSSS/FFFFFF.png``, ``label_2/SSSS.txt`` (each line begins
  with the frame number and the track id, then the object fields),
  ``calib/SSSS.txt``. In tracking labels ``truncated`` is a level 0/1/2
  rather than a fraction, so "truncation < 0.15" keeps level 0 there.

The true distance of an object is horizontal (in the x-z plane of the
rectified camera-0 frame) and measured from the centre of the camera that
took the image, camera 2 (P2's centre, see
:func:`~camrange.camera.read_kitti_calib`; 6 cm left of camera 0): to the
nearest point of the 3D box's footprint, the ``l x w`` rectangle at yaw
``rotation_y`` around the bottom centre ``(x, z)`` (``target="nearest"``, what a
ground-plane ranger sees), or to its centre (``target="center"``). The
estimate of each distance method comes from :func:`camrange.distance.estimate_distances`
with the camera built from P2 and a level pose at ``camera_height_m``
(KITTI's colour cameras sit 1.65 m above the road).
"""

from __future__ import annotations

import functools
import stat
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from camrange import imagefiles
from camrange.camera import Camera, Pose, PoseUncertainty, read_kitti_calib
from camrange.detect.detections import Detections
from camrange.detect.labels.kitti import (
    KITTI_CLASSES,
    KittiLabels,
    read_kitti_label,
    read_kitti_tracking_label,
)
from camrange.distance import SELFCAL_ROLLS, Poi, PositionModel, SelfCalRoll
from camrange.errors import CamrangeError, check_shape
from camrange.evaluate.frames import (
    SELFCAL_CHOICES,
    FrameResult,
    FrameSkipped,
    ObjectSet,
    SelfCal,
    check_folder,
    check_searchable,
    estimate_all,
    evaluate_or_skip,
    folder_entries,
    folder_prefixes,
    self_calibrate,
    summarize,
)
from camrange.paths import look
from camrange.textfiles import os_reason

__all__ = [
    "KITTI_CAMERA_HEIGHT_M",
    "KITTI_TARGETS",
    "EstimationSetup",
    "KittiFrame",
    "KittiSetup",
    "KittiTarget",
    "check_kitti_calib",
    "check_kitti_folder",
    "evaluate_frame",
    "footprint_distance_m",
    "image_size",
    "iter_kitti_frames",
    "iter_kitti_results",
    "kitti_visible_doc",
    "read_kitti_tracking_label",
    "true_distance_m",
    "visible_mask",
]

#: Height of KITTI's cameras above the road (m), KITTI setup page / Geiger et al. 2013.
KITTI_CAMERA_HEIGHT_M = 1.65
#: Typical size (px) of KITTI's rectified colour images (they vary by a few pixels per drive).
KITTI_IMAGE_SIZE_WH = (1242, 375)

KittiTarget = Literal["nearest", "center"]
#: Choices of the true-distance target point (the CLI's ``--target``).
KITTI_TARGETS: tuple[str, ...] = ("nearest", "center")

#: The "clearly visible" subset reported beside all objects.
VISIBLE_MAX_TRUNCATION = 0.15
VISIBLE_MAX_OCCLUSION = 1


def footprint_distance_m(
    location_xz_m: np.ndarray,
    size_lw_m: np.ndarray,
    rotation_y_rad: np.ndarray,
    origin_xz_m: Sequence[float] | np.ndarray = (0.0, 0.0),
    target: KittiTarget = "nearest",
) -> np.ndarray:
    """Horizontal distance from a point to objects' footprints (KITTI box convention).

    The footprint of a KITTI 3D box is the rectangle of length ``l`` along
    the object's heading and width ``w`` across it, centred on the bottom
    centre ``(x, z)`` and turned by ``rotation_y`` about the camera's y axis
    (down): an object point ``(p, q)`` (``p`` along ``l``, ``q`` along ``w``)
    is at ``x = x0 + p cos(ry) + q sin(ry)``, ``z = z0 - p sin(ry) + q cos(ry)``
    (the devkit's corner formula).

    Parameters
    ----------
    location_xz_m : array_like, shape (N, 2), metres
        Footprint centres ``(x, z)`` in the rectified camera-0 frame.
    size_lw_m : array_like, shape (N, 2), metres
        Length and width ``(l, w)``.
    rotation_y_rad : array_like, shape (N,), radians
        Yaw about the camera y axis.
    origin_xz_m : array_like, shape (2,), metres
        Where the distance is measured from (the camera centre's ``x, z``).
    target : {"nearest", "center"}
        Nearest point of the rectangle (0 if the origin is inside it) or its centre.

    Returns
    -------
    numpy.ndarray, shape (N,), metres

    Examples
    --------
    A 4 x 2 m car straight ahead at 10 m: seen side on (ry = 0, length along
    x) its near long side is 1 m closer, driving away (ry = pi/2) its rear 2 m.

    >>> footprint_distance_m([[0.0, 10.0]] * 2, [[4.0, 2.0]] * 2, [0.0, np.pi / 2]).round(9).tolist()
    [9.0, 8.0]
    >>> footprint_distance_m([[3.0, 4.0]], [[4.0, 2.0]], [0.0], target="center").tolist()
    [5.0]
    """
    c = np.asarray(location_xz_m, dtype=np.float64)
    size = np.asarray(size_lw_m, dtype=np.float64)
    ry = np.asarray(rotation_y_rad, dtype=np.float64).reshape(-1)
    check_shape("location_xz_m", c, (None, 2))
    check_shape("size_lw_m", size, (c.shape[0], 2))
    check_shape("rotation_y_rad", ry, (c.shape[0],))
    o = np.asarray(origin_xz_m, dtype=np.float64).reshape(2)
    qx, qz = o[0] - c[:, 0], o[1] - c[:, 1]
    if target == "center":
        return np.hypot(qx, qz)
    if target != "nearest":
        raise ValueError(f"target: expected one of {', '.join(KITTI_TARGETS)}, got {target!r}")
    cos, sin = np.cos(ry), np.sin(ry)
    along = cos * qx - sin * qz  # inverse of the rotation above
    across = sin * qx + cos * qz
    d_along = np.maximum(np.abs(along) - size[:, 0] / 2.0, 0.0)
    d_across = np.maximum(np.abs(across) - size[:, 1] / 2.0, 0.0)
    return np.hypot(d_along, d_across)


def true_distance_m(
    labels: KittiLabels, camera_center_m: np.ndarray, target: KittiTarget = "nearest"
) -> np.ndarray:
    """True horizontal distance of each labelled object from a camera centre.

    Parameters
    ----------
    labels : KittiLabels
        Objects with 3D boxes (``dimensions_hwl_m``, ``location_xyz_m``, ``rotation_y_rad``).
    camera_center_m : array_like, shape (3,), metres
        Camera centre in the rectified camera-0 frame (``read_kitti_calib``'s second value).
    target : {"nearest", "center"}
        See :func:`footprint_distance_m`.

    Returns
    -------
    numpy.ndarray, shape (N,), metres
    """
    center = np.asarray(camera_center_m, dtype=np.float64).reshape(3)
    return footprint_distance_m(
        labels.location_xyz_m[:, [0, 2]],
        labels.dimensions_hwl_m[:, [2, 1]],
        labels.rotation_y_rad,
        center[[0, 2]],
        target,
    )


def visible_mask(labels: KittiLabels) -> np.ndarray:
    """Objects with truncation < 0.15 and occlusion <= 1, shape (N,) bool."""
    return (labels.truncation < VISIBLE_MAX_TRUNCATION) & (labels.occlusion <= VISIBLE_MAX_OCCLUSION)


def image_size(path: str | Path) -> tuple[int, int]:
    """Width and height (px) of an image, from the PNG header or by decoding it.

    Raises
    ------
    CamrangeError
        The file is missing or not a readable image.
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            head = fh.read(24)
    except OSError as exc:  # in the words of camrange's image readers (no such file, Permission denied)
        reason = imagefiles.why_unreadable(path, error=exc)
        raise CamrangeError(f"cannot read image {path}: {reason}") from exc
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR":
        width, height = struct.unpack(">II", head[16:24])
        if width > 0 and height > 0:
            return int(width), int(height)
    import cv2

    image = imagefiles.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise CamrangeError(f"{path}: not a readable image")
    return int(image.shape[1]), int(image.shape[0])


@dataclass(frozen=True)
class KittiFrame:
    """One frame to evaluate: its name, image, calib file and a way to read its labels."""

    frame: str
    image_path: Path
    calib_path: Path
    label_path: Path
    labels: KittiLabels | None = field(default=None, repr=False)

    def read_labels(self) -> KittiLabels:
        """The frame's objects (DontCare dropped)."""
        return self.labels if self.labels is not None else read_kitti_label(self.label_path)


def _empty_labels() -> KittiLabels:
    z = np.zeros(0)
    return KittiLabels(
        Detections(np.zeros((0, 4)), z, np.zeros(0, np.int64), KITTI_CLASSES),
        z,
        np.zeros(0, np.int64),
        z,
        np.zeros((0, 3)),
        np.zeros((0, 3)),
        z,
    )


def iter_kitti_frames(
    root: str | Path, calib: str | Path | None = None
) -> Iterator[KittiFrame | FrameSkipped]:
    """The frames of a KITTI object or tracking folder, sorted by name.

    Parameters
    ----------
    root : str or Path
        Folder with ``label_2`` and ``image_2`` (and ``calib``); the layout is
        tracking when ``image_2`` holds sub-folders (one per sequence).
    calib : str or Path, optional
        A calib file to use for every frame instead of ``calib/``, checked
        once up front (:func:`check_kitti_calib`).

    Yields
    ------
    KittiFrame or FrameSkipped
        A frame whose label file cannot be read, or that lacks its image or
        calib file, is yielded as :class:`FrameSkipped` with the reason; a
        tracking sequence whose label file or calib file is bad, or whose
        image folder cannot be read (``cannot read folder
        image_2/0001: Permission denied``), once for the whole sequence (``0001/*``).

    Raises
    ------
    CamrangeError
        *root* has no ``label_2`` or ``image_2`` folder, one of its folders
        cannot be read (:func:`check_kitti_folder`; ``calib/`` too, without
        *calib*), or *calib* is not a readable calib file with a valid P2.
    """
    root = Path(root)
    image_entries, sequences, labels = _kitti_listing(root)
    label_dir, image_dir, calib_dir = root / "label_2", root / "image_2", root / "calib"
    fixed_calib = check_kitti_calib(calib) if calib is not None else None
    if fixed_calib is None and _subfolder(root, "calib"):  # its files are looked up by name
        names = [p.stem for p in sequences or labels or image_entries]
        check_searchable(calib_dir, f"{names[0]}.txt" if names else ".")
    if not sequences:  # object layout
        names = sorted({p.stem for p in labels} | {p.stem for p in image_entries if p.name.endswith(".png")})
        for name in names:
            frame = KittiFrame(
                name,
                image_dir / f"{name}.png",
                fixed_calib or calib_dir / f"{name}.txt",
                label_dir / f"{name}.txt",
            )
            problem = _missing(frame, fixed_calib is None)
            yield FrameSkipped(name, problem) if problem else frame
        return
    for seq_dir in sequences:
        seq = seq_dir.name
        label_path = label_dir / f"{seq}.txt"
        try:
            per_frame = read_kitti_tracking_label(label_path)
            entries = folder_entries(seq_dir)  # a sequence's images it cannot read: said once for it
        except CamrangeError as exc:
            yield FrameSkipped(f"{seq}/*", str(exc))
            continue
        seq_calib = calib_dir / f"{seq}.txt"
        problem = _file_problem(seq_calib, "calib file", _CALIB_HINT) if fixed_calib is None else ""
        if problem:  # said once, as a bad label file is
            yield FrameSkipped(f"{seq}/*", problem)
            continue
        if fixed_calib is None:
            try:  # a bad calib is said once for its sequence, as a bad label file is
                check_kitti_calib(seq_calib)
            except CamrangeError as exc:
                yield FrameSkipped(f"{seq}/*", str(exc))
                continue
        images = {
            int(p.stem): p
            for p in entries
            if p.name.endswith(".png") and p.stem.isascii() and p.stem.isdigit()
        }
        for number in sorted(set(images) | set(per_frame)):
            name = f"{seq}/{number:06d}"
            frame = KittiFrame(
                name,
                images.get(number, seq_dir / f"{number:06d}.png"),
                fixed_calib or seq_calib,
                label_path,
                per_frame.get(number, _empty_labels()),
            )
            problem = _missing(frame, fixed_calib is None)
            yield FrameSkipped(name, problem) if problem else frame


def check_kitti_folder(root: str | Path) -> Path:
    """*root* if it is a folder with ``label_2/`` and ``image_2/`` (a KITTI object or tracking folder).

    Its folders must be readable as the frames are found in them: ``image_2/``
    (and a tracking folder's sequences) and an object folder's ``label_2/``
    listed and looked into, a tracking folder's ``label_2/`` looked into
    (its files are looked up by name, as *root*'s folders are: *root* itself
    need not be listed). A folder that cannot be is said once, before any
    frame, since none of its frames could be read.

    Raises
    ------
    CamrangeError
        ``R: no such folder``, ``R: not a folder (give a KITTI object or
        tracking folder)``, ``R: not a KITTI object or tracking folder (no
        label_2/)``, or ``cannot read folder F: Permission denied`` (F is
        *root*, its ``label_2/`` or ``image_2/``: mode ``000``, or ``444``,
        listed but not searchable).
    """
    root = Path(root)
    _kitti_listing(root)
    return root


def _kitti_listing(root: Path) -> tuple[list[Path], list[Path], list[Path]]:
    """The entries of ``image_2/``, its sequence folders, and the label files of an object ``label_2/``.

    The checks of :func:`check_kitti_folder`.
    """
    check_folder(root, "give a KITTI object or tracking folder")
    check_searchable(root, "label_2")  # a root not searchable is said as itself, not as its label_2/
    for name in ("label_2", "image_2"):
        if not _subfolder(root, name):
            raise CamrangeError(f"{root}: not a KITTI object or tracking folder (no {name}/)")
    images = folder_entries(root / "image_2")
    sequences = [p for p in images if imagefiles.is_folder(p)]
    if sequences:  # tracking: label_2/SSSS.txt looked up by name
        check_searchable(root / "label_2", f"{sequences[0].name}.txt")
        return images, sequences, []
    labels = [p for p in folder_entries(root / "label_2") if p.name.endswith(".txt")]
    return images, sequences, labels


def _subfolder(root: Path, name: str) -> bool:
    """Whether ``root/name`` is a folder (or a link to one); one that cannot be looked at is said."""
    path = root / name
    mode, refusal = look(path)
    if refusal is not None:  # a link into a folder without search permission
        raise CamrangeError(f"cannot read folder {path}: {os_reason(refusal)}") from refusal
    return mode is not None and stat.S_ISDIR(mode)  # a dangling link is none


_CALIB_HINT = " (pass --calib FILE to use one P2 for all frames)"


def _file_problem(path: Path, what: str, hint: str = "") -> str:
    """Why *path* is not a regular file to read: ``no WHAT PATH`` (missing, a folder, a FIFO), or the refusal.

    A link into a folder without search permission is ``cannot read WHAT PATH:
    Permission denied`` (``Path.is_file()`` raised there).
    """
    mode, refusal = look(path)
    if refusal is not None:
        return f"cannot read {what} {path}: {os_reason(refusal)}"
    return "" if mode is not None and stat.S_ISREG(mode) else f"no {what} {path}{hint}"


def _missing(frame: KittiFrame, per_frame_calib: bool) -> str:
    return (
        _file_problem(frame.label_path, "label file")
        or _file_problem(frame.image_path, "image")
        or _file_problem(frame.calib_path, "calib file", _CALIB_HINT if per_frame_calib else "")
    )


def check_kitti_calib(path: str | Path) -> Path:
    """*path* if it is a KITTI calib file with a valid P2 (12 numbers, positive focal lengths).

    The image size does not enter the check (KITTI calib files hold none).

    Raises
    ------
    CamrangeError
        Naming the file and the problem: missing, a folder or unreadable, as
        every input is said (``cannot read KITTI calib F: no such file``,
        ``... F: a folder, not a file``, ``... F: Permission denied``, the
        words of ``camera from-kitti``), no P2 line or a malformed one.
    """
    path = Path(path)
    mode, refusal = look(path)
    if mode is None and refusal is None:  # a dangling link, a file on the way, a NUL in the name too
        raise CamrangeError(f"cannot read KITTI calib {path}: {os_reason(FileNotFoundError())}")
    if mode is not None and stat.S_ISDIR(mode):  # refused (a folder on the way): the reader says it
        raise CamrangeError(f"cannot read KITTI calib {path}: {os_reason(IsADirectoryError())}")
    read_kitti_calib(path, *KITTI_IMAGE_SIZE_WH)
    return path


@dataclass(frozen=True)
class EstimationSetup:
    """The estimation options every evaluation shares (``eval kitti`` and ``eval synth``).

    Parameters
    ----------
    selfcal : {"none", "pitch", "pitch_height", "pitch_roll", "pitch_roll_height"}
        Fit the pitch (and height) per frame to the frame's boxes with
        :func:`camrange.distance.estimate_pitch` (boxes and class priors, never
        the true distances).
    selfcal_roll : {"ground", "camera"}
        What a fitted roll is (:data:`camrange.distance.SELFCAL_ROLLS`): the ground's
        sideways tilt (the boxes keep the given roll's turn) or the camera's own.
    target : {"nearest", "center"}
        True-distance target point, see :func:`footprint_distance_m`.
    position_model : {"exact", "paper"}
    poi : {"bottom_center", "nearest_corner"}
        Passed to :func:`camrange.distance.estimate_distances`.
    """

    selfcal: SelfCal = "none"
    target: KittiTarget = "nearest"
    position_model: PositionModel = "exact"
    poi: Poi = "bottom_center"
    selfcal_roll: SelfCalRoll = "ground"

    def __post_init__(self) -> None:
        if self.selfcal not in SELFCAL_CHOICES:
            raise ValueError(f"selfcal: expected one of {', '.join(SELFCAL_CHOICES)}, got {self.selfcal!r}")
        if self.selfcal_roll not in SELFCAL_ROLLS:
            raise ValueError(
                f"selfcal_roll: expected one of {', '.join(SELFCAL_ROLLS)}, got {self.selfcal_roll!r}"
            )
        if self.target not in KITTI_TARGETS:
            raise ValueError(f"target: expected one of {', '.join(KITTI_TARGETS)}, got {self.target!r}")


@dataclass(frozen=True)
class KittiSetup(EstimationSetup):
    """How the KITTI frames are evaluated (one field per ``eval kitti`` option).

    The estimation options are those of :class:`EstimationSetup`; a frame where
    the self-calibration is impossible (no whole box of a known class) keeps the
    given pose.

    Parameters
    ----------
    camera_height_m : float
        Height of camera 2 above the road (m); KITTI's is 1.65.
    pitch_deg : float
        Camera pitch (deg, + down); KITTI's cameras are level (0).
    uncertainty : PoseUncertainty
        One-sigma errors of the error propagation.
    """

    camera_height_m: float = KITTI_CAMERA_HEIGHT_M
    pitch_deg: float = 0.0
    uncertainty: PoseUncertainty = field(default_factory=PoseUncertainty)


def _pose(setup: KittiSetup) -> Pose:
    try:
        return Pose(height_m=setup.camera_height_m, pitch_deg=setup.pitch_deg)
    except ValueError as exc:
        raise CamrangeError(str(exc)) from exc


def evaluate_frame(frame: KittiFrame, setup: KittiSetup | None = None) -> FrameResult:
    """Estimate the distance of every labelled object of a frame by each method.

    Parameters
    ----------
    frame : KittiFrame
        From :func:`iter_kitti_frames`.
    setup : KittiSetup, optional
        Camera pose, uncertainties, self-calibration, target and model choices.

    Returns
    -------
    FrameResult

    Raises
    ------
    CamrangeError
        The image, label or calib file cannot be read, or an object is not in
        front of the camera (location ``z <= 0``, e.g. KITTI's -1000 of a
        missing 3D box) or its 3D box puts the camera inside its footprint (a
        true distance of 0): :func:`iter_kitti_results` skips such a frame
        with this reason.
    """
    setup = setup or KittiSetup()
    labels = frame.read_labels()
    width, height = image_size(frame.image_path)
    model, center = read_kitti_calib(frame.calib_path, width, height)
    camera = Camera(model, _pose(setup), setup.uncertainty)
    names = labels.detections.class_name
    xyxy = labels.detections.xyxy
    truth = true_distance_m(labels, center, setup.target)
    bad = np.flatnonzero(~(truth > 0))
    if bad.size:
        k = int(bad[0])
        raise CamrangeError(
            f"{frame.label_path}: object {k} ({names[k]}) of frame {frame.frame}: its 3D box gives a true "
            f"distance of {truth[k]:g} m (the camera would stand inside its footprint)"
        )
    behind = np.flatnonzero(~(labels.distance_m > 0))
    if behind.size:  # KITTI labels objects in front; -1000 is its "no 3D box" (results files)
        k = int(behind[0])
        raise CamrangeError(
            f"{frame.label_path}: object {k} ({names[k]}) of frame {frame.frame}: behind the camera "
            f"(location z = {labels.distance_m[k]:g} m; a labelled object must be in front, z > 0)"
        )
    camera, upright_roll_deg = self_calibrate(camera, xyxy, names, setup.selfcal, setup.selfcal_roll)
    estimates, statuses = estimate_all(camera, xyxy, names, setup.position_model, setup.poi, upright_roll_deg)
    return FrameResult(
        frame=frame.frame,
        class_name=np.asarray(names, dtype=str).reshape(-1),
        truncation=labels.truncation,
        occlusion=labels.occlusion,
        visible=visible_mask(labels),
        truth_m=truth,
        estimate_m=estimates,
        status=statuses,
        box_height_px=xyxy[:, 3] - xyxy[:, 1],
        pitch_deg=camera.pose.pitch_deg,
        camera_height_m=camera.pose.height_m,
        upright_roll_deg=upright_roll_deg,
    )


#: What makes two frames one (:func:`_frame_key`): resolved label file and image, tracking frame number.
_FrameKey = tuple[Path, Path, str]


def iter_kitti_results(
    roots: Sequence[str | Path],
    setup: KittiSetup | None = None,
    *,
    calib: str | Path | None = None,
    warnings: list[str] | None = None,
) -> Iterator[FrameResult | FrameSkipped]:
    """Evaluate every frame of one or more KITTI folders, skipping (and yielding) bad frames.

    Frame names are prefixed with the folder name when there are several
    folders (``object/000000``, ``0001/0001/000003``), with more of its path
    where two names are the same (``a/object/000000``, ``b/object/000000``;
    :func:`~camrange.evaluate.frames.folder_prefixes`). Every folder is
    checked, and its frames listed, when this is called, before any frame is
    evaluated (:func:`check_kitti_folder`): a bad folder given after good ones
    is refused before any result is written. A frame that is the same as an
    earlier one (its label file and image are the same files, e.g. links to
    them in another folder or the same; in a tracking sequence, the same frame
    number too) is evaluated once, when its calib file gives the same P2 (the
    same file, or a copy). With a calib that gives another P2 it is another
    measurement of the same objects (the true distances from camera 2 and
    every estimate come from P2) and is evaluated too; where two or more such
    copies are evaluated, a warning says how many times their objects count in
    the summary (twice, 3 times, ...). A copy that is skipped (its calib file cannot be read, or its P2
    puts the camera inside an object's footprint, ...) is no measurement: it
    is not compared (no warning, its ``skipped`` line says why), and the
    copies evaluated are compared among themselves.

    Parameters
    ----------
    roots : sequence of str or Path
        KITTI object or tracking folders.
    setup : KittiSetup, optional
    calib : str or Path, optional
        One calib file for every frame (see :func:`iter_kitti_frames`).
    warnings : list of str, optional
        Receives, when this is called, one line per frame left out as a repeat
        (``obj2/000001 is the same frame as obj/000001 (the same label file and
        image); evaluated once``) and one per tracking sequence for several
        frames of it (``31 frames of trk2/0001 (000000 to 000030) are the same
        frames as in trk/0001 ...``); and, after the last result, the same for
        the copies evaluated with another P2, from what was evaluated: one
        line per frame (or a tracking sequence's frames) of which two or more
        copies were, with the number of objects and how many times they count
        (``obj2/000001 has the same label file and image as obj/000001 but
        another P2 (obj2/calib/000001.txt, not obj/calib/000001.txt);
        evaluated with each, so its 4 objects count twice``; with three P2,
        ``b/000001 and c/000001 have the same label file and image as
        obj/000001 but other P2s (b/calib/000001.txt and c/calib/000001.txt,
        not obj/calib/000001.txt); evaluated with each, so its 4 objects count
        3 times``).

    Raises
    ------
    CamrangeError
        A folder is not a KITTI object or tracking folder.
    """
    setup = setup or KittiSetup()
    for root in roots:
        check_kitti_folder(root)
    items: list[tuple[str, KittiFrame | FrameSkipped]] = []  # (prefix, frame)
    evaluated: dict[_FrameKey, list[tuple[str, Path]]] = {}  # key -> (frame, calib) of each P2
    notes: dict[tuple[str, str], list[tuple[str, str]]] = {}  # (where, where first) -> (frame, first)
    p2 = functools.cache(_p2)  # a tracking sequence's calib file is compared once, not per frame
    for root, prefix in zip(roots, folder_prefixes(roots), strict=True):
        for frame in iter_kitti_frames(root, calib):
            if isinstance(frame, KittiFrame):
                name = prefix + frame.frame
                earlier = evaluated.setdefault(_frame_key(frame), [])
                own = p2(frame.calib_path)
                same = next((n for n, c in earlier if p2(c) == own), None)
                if same is not None:  # the same measurement: evaluated once (said in one line for a sequence)
                    where = (name, same) if frame.labels is None else (_seq(name), _seq(same))
                    notes.setdefault(where, []).append((name, same))
                    continue
                earlier.append((name, frame.calib_path))  # another P2: another measurement
            items.append((prefix, frame))
    if warnings is not None:
        warnings.extend(_repeat_line(*where, pairs) for where, pairs in notes.items())
    several = {key for key, copies in evaluated.items() if len(copies) > 1}  # frames with several P2
    return _evaluate_kitti_frames(items, setup, several, warnings)


def _seq(name: str) -> str:
    return name.rpartition("/")[0]


def _repeat_line(where: str, first: str, pairs: list[tuple[str, str]]) -> str:
    """The warning for repeats (frame, first) of one frame, or of a tracking sequence's frames, left out."""
    if len(pairs) == 1:
        name, first_name = pairs[0]
        return f"{name} is the same frame as {first_name} (the same label file and image); evaluated once"
    numbers = [name.rpartition("/")[2] for name, _ in pairs]
    frames = f"{len(pairs)} frames of {where} ({numbers[0]} to {numbers[-1]})"
    return f"{frames} are the same frames as in {first} (the same label file and images); evaluated once"


def _times(k: int) -> str:
    """How many times a thing evaluated *k* times counts: ``twice``, ``3 times``."""
    return "twice" if k == 2 else f"{k} times"


def _several_p2_line(
    wheres: tuple[str, ...], calibs: tuple[Path, ...], frames: list[tuple[tuple[str, ...], int]]
) -> str:
    """The warning for frames evaluated with several P2, each once per P2 (its copies all evaluated).

    *wheres* are the copies (a frame, or a tracking sequence) in the order
    evaluated, *calibs* their calib files; *frames* are (the names of its
    copies, number of objects) of one frame, or of a tracking sequence's
    frames, each evaluated with all of *calibs*. The first copy is named as
    the one the others repeat; the count is of the copies, ``twice`` for two,
    ``3 times`` for three.
    """
    (first, *later), (first_calib, *later_calibs) = wheres, calibs
    n = sum(count for _, count in frames)
    times = _times(len(wheres))
    objects = f"{n} object{'s count' if n != 1 else ' counts'} {times}"
    if len(later) == 1:
        others, p2 = later[0], f"another P2 ({later_calibs[0]}, not {first_calib})"
    else:
        others = _and(later)
        p2 = f"other P2s ({_and([str(c) for c in later_calibs])}, not {first_calib})"
    if len(frames) == 1:
        counted = f"its {objects}" if n else f"the frame counts {times} (it has no objects)"
        has = "has" if len(later) == 1 else "have"
        return (
            f"{others} {has} the same label file and image as {first} but {p2}; evaluated with each, "
            f"so {counted}"
        )
    numbers = [names[0].rpartition("/")[2] for names, _ in frames]
    counted = f"their {objects}" if n else f"these frames count {times} (they have no objects)"
    return (
        f"{len(frames)} frames of {others} ({numbers[0]} to {numbers[-1]}) have the same label file and "
        f"images as in {first} but {p2}; evaluated with each, so {counted}"
    )


def _and(items: Sequence[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


def _p2(path: Path) -> object:
    """What of a calib file enters an evaluation: its P2's camera and centre (or the file, if unreadable)."""
    try:
        model, center = read_kitti_calib(path, *KITTI_IMAGE_SIZE_WH)
    except CamrangeError:  # evaluating its frame says why: the file stands for itself
        return path.resolve()
    return model, tuple(center.tolist())


def _frame_key(frame: KittiFrame) -> _FrameKey:
    """What makes two frames one: the resolved label file and image (and a tracking frame's number)."""
    number = frame.frame.rpartition("/")[2] if frame.labels is not None else ""
    return frame.label_path.resolve(), frame.image_path.resolve(), number


def _evaluate_kitti_frames(
    items: Sequence[tuple[str, KittiFrame | FrameSkipped]],
    setup: KittiSetup,
    several: set[_FrameKey],
    warnings: list[str] | None,
) -> Iterator[FrameResult | FrameSkipped]:
    """Evaluate the frames; then say which of those *several* (reached with several P2) count more than once.

    A frame counts as many times as its copies that were evaluated (a copy
    skipped counts none), said in one line for the frame, or for a tracking
    sequence's frames with the same copies, naming the first copy evaluated
    and the others.
    """
    copies: dict[_FrameKey, list[tuple[str, Path, int]]] = {}  # key -> (frame, calib, objects) evaluated
    for prefix, frame in items:
        if isinstance(frame, FrameSkipped):
            yield FrameSkipped(prefix + frame.frame, frame.reason)
            continue
        result = evaluate_or_skip(prefix, frame.frame, evaluate_frame, frame, setup)
        if several and isinstance(result, FrameResult) and (key := _frame_key(frame)) in several:
            copies.setdefault(key, []).append((result.frame, frame.calib_path, len(result)))
        yield result
    if warnings is None:
        return
    # (copies' wheres, their calibs) -> (copies' names, objects) of each frame: a sequence's in one line
    groups: dict[tuple[tuple[str, ...], tuple[Path, ...]], list[tuple[tuple[str, ...], int]]] = {}
    for key, evaluated in copies.items():
        if len(evaluated) < 2:
            continue
        names = tuple(name for name, _, _ in evaluated)
        wheres = names if not key[2] else tuple(_seq(name) for name in names)  # key[2]: a tracking frame
        calibs = tuple(calib for _, calib, _ in evaluated)
        groups.setdefault((wheres, calibs), []).append((names, evaluated[0][2]))
    warnings.extend(_several_p2_line(*group, frames) for group, frames in groups.items())


def kitti_visible_doc(objects: ObjectSet, method: str = "fused") -> dict[str, object]:
    """:func:`~camrange.evaluate.frames.summarize` of objects with truncation < 0.15, occlusion <= 1."""
    return {
        "subset": "truncation < 0.15 and occlusion <= 1",
        "max_truncation": VISIBLE_MAX_TRUNCATION,
        "max_occlusion": VISIBLE_MAX_OCCLUSION,
        **summarize(objects[objects.visible], method),
    }
