"""Frame sources for ``camrange measure``: one image, a folder, a video file, a live camera.

Every source yields :class:`Frame` records in order. A frame that cannot be
decoded is yielded with ``image=None`` and an ``error`` message so that the
caller reports it and carries on with the rest of the batch; only a source
that cannot be opened at all raises :class:`~camrange.errors.CamrangeError`.
"""

from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from camrange.errors import CamrangeError

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "Frame",
    "FrameSource",
    "images_in",
    "open_source",
    "read_image",
]

IMAGE_SUFFIXES = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm"})
VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv"})


@dataclass(frozen=True)
class Frame:
    """One input frame.

    Attributes
    ----------
    index : int
        Position in the source (0-based).
    time_s : float
        Timestamp (s) for video and cameras; NaN for still images.
    source : str
        File name (images) or ``"video.mp4#index"``.
    image : numpy.ndarray or None
        BGR ``uint8`` (H, W, 3); None when the frame could not be read.
    error : str
        Why the frame could not be read ("" when it could).
    """

    index: int
    time_s: float
    source: str
    image: np.ndarray | None
    error: str = ""


def read_image(path: str | Path) -> np.ndarray:
    """Read an image as BGR ``uint8`` (H, W, 3), raising :class:`CamrangeError` if unreadable.

    Grey images are expanded to three channels and alpha is dropped.
    """
    path = Path(path)
    data = np.fromfile(str(path), dtype=np.uint8) if path.is_file() else None
    if data is None:
        raise CamrangeError(f"cannot read image {path}: no such file")
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise CamrangeError(f"cannot read image {path}: not a decodable image (truncated or wrong format)")
    return image


@dataclass(frozen=True)
class FrameSource(ABC):
    """An opened input: its kind, a human-readable name, and its frames."""

    kind: str  # "image" | "folder" | "video" | "camera"
    name: str
    n_frames: int | None
    fps: float

    @abstractmethod
    def frames(self) -> Iterator[Frame]:
        """Yield the frames in order."""


@dataclass(frozen=True)
class _Images(FrameSource):
    paths: tuple[Path, ...] = ()

    def frames(self) -> Iterator[Frame]:
        for i, path in enumerate(self.paths):
            try:
                yield Frame(i, math.nan, str(path), read_image(path))
            except CamrangeError as exc:
                yield Frame(i, math.nan, str(path), None, str(exc))


@dataclass(frozen=True)
class _Video(FrameSource):
    target: str | int = ""

    def frames(self) -> Iterator[Frame]:
        cap = cv2.VideoCapture(self.target)
        if not cap.isOpened():
            raise CamrangeError(f"cannot open {self.name}")
        fps = self.fps if self.fps > 0 else 30.0
        try:
            index = 0
            while True:
                ok, image = cap.read()
                if not ok or image is None:
                    if self.n_frames is not None and index < self.n_frames:
                        yield Frame(
                            index,
                            index / fps,
                            f"{self.name}#{index}",
                            None,
                            f"frame {index} of {self.n_frames} could not be decoded "  # source names the file
                            "(truncated video?); stopping there",
                        )
                    return
                yield Frame(index, index / fps, f"{self.name}#{index}", image)
                index += 1
        finally:
            cap.release()


def images_in(folder: Path) -> tuple[Path, ...]:
    """The image files of *folder* (by suffix, :data:`IMAGE_SUFFIXES`), sorted by name.

    Raises
    ------
    CamrangeError
        When it holds none, naming the suffixes looked for.
    """
    paths = tuple(sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES))
    if not paths:
        looked = ", ".join(sorted(IMAGE_SUFFIXES))
        raise CamrangeError(f"no images in folder {folder} (looked for {looked})")
    return paths


def open_source(spec: str | Path) -> FrameSource:
    """Open an image, a folder of images, a video file or ``camera:N``.

    Parameters
    ----------
    spec : str or Path
        The ``INPUT`` of ``camrange measure``.

    Raises
    ------
    CamrangeError
        The input does not exist, has an unknown type, is an empty folder, or
        a video/camera that cannot be opened.
    """
    text = str(spec)
    match = re.fullmatch(r"camera:(\d+)", text)
    if match:
        cap = cv2.VideoCapture(int(match.group(1)))
        opened = cap.isOpened()
        fps = cap.get(cv2.CAP_PROP_FPS) if opened else 0.0
        cap.release()
        if not opened:
            raise CamrangeError(f"cannot open camera {match.group(1)} (no such device here?)")
        return _Video("camera", text, None, fps or 30.0, int(match.group(1)))
    path = Path(text)
    if not path.exists():
        raise CamrangeError(f"input not found: {path}")
    if path.is_dir():
        paths = images_in(path)
        return _Images("folder", str(path), len(paths), math.nan, paths)
    suffix = path.suffix.lower()
    if suffix in IMAGE_SUFFIXES:
        return _Images("image", str(path), 1, math.nan, (path,))
    if suffix in VIDEO_SUFFIXES:
        cap = cv2.VideoCapture(str(path))
        opened = cap.isOpened()
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) if opened else 0
        fps = float(cap.get(cv2.CAP_PROP_FPS)) if opened else 0.0
        cap.release()
        if not opened:
            raise CamrangeError(f"cannot open video {path} (not a video, or a codec this OpenCV lacks)")
        return _Video("video", str(path), n if n > 0 else None, fps or 30.0, str(path))
    raise CamrangeError(
        f"unknown input type {path.suffix!r} for {path}: give an image, a folder, a video or camera:N"
    )
