"""A detector for synthetic scenes: objects found by their key colours.

The renderer (:mod:`camrange.synth`) paints each object class in a flat,
saturated key colour (:data:`camrange.synth.scene.CLASS_KEYS_BGR`), then
shades, blurs and adds noise to the image. This detector works on that colour
image alone (never on the label or instance images): it converts to HSV,
keeps the pixels whose hue lies within ``hue_tol_deg`` of a class's key hue
and whose saturation and value are high enough, removes speckles with a
morphological opening, and reports one box per 8-connected component. Its
boxes therefore carry real pixel error (blurred edges cut at a saturation
threshold, noise), and objects of one class that touch in the image merge,
as with any segmentation-based detector.

Box convention: :class:`~camrange.detect.detections.Detections` (origin at the
top-left corner of the top-left pixel): a component covering columns
``u0..u1`` and rows ``v0..v1`` gives ``(u0, v0, u1 + 1, v1 + 1)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from camrange.detect.detections import Detections
from camrange.errors import CamrangeError

__all__ = ["DEFAULT_KEYS_BGR", "ColourKeyDetector", "colour_key_factory", "detect_colour_keys", "key_mask"]

#: The renderer's class keys (BGR), repeated here so that ``detect`` does not import ``synth``.
DEFAULT_KEYS_BGR: dict[str, tuple[int, int, int]] = {
    "fence": (40, 40, 220),
    "car": (30, 200, 215),
    "pillar": (50, 190, 40),
    "box": (215, 60, 40),
    "person": (200, 40, 195),
}


def _hue_deg(bgr: tuple[int, int, int]) -> float:
    px = np.array([[bgr]], dtype=np.uint8)
    return float(cv2.cvtColor(px, cv2.COLOR_BGR2HSV_FULL)[0, 0, 0]) * 360.0 / 256.0


def key_mask(
    hsv: np.ndarray, hue_deg: float, hue_tol_deg: float, min_saturation: float, min_value: float
) -> np.ndarray:
    """Pixels of an HSV image (OpenCV ``HSV_FULL``, uint8) that match one key hue.

    Parameters
    ----------
    hsv : numpy.ndarray, shape (H, W, 3), uint8
        ``cv2.cvtColor(image, cv2.COLOR_BGR2HSV_FULL)``: hue 0-255 for 0-360 deg.
    hue_deg, hue_tol_deg : float
        Key hue and accepted circular distance (deg).
    min_saturation, min_value : float
        Thresholds in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (H, W), bool
    """
    hue = hsv[..., 0].astype(np.float32) * (360.0 / 256.0)
    diff = np.abs((hue - hue_deg + 180.0) % 360.0 - 180.0)
    return (
        (diff <= hue_tol_deg)
        & (hsv[..., 1] >= round(min_saturation * 255))
        & (hsv[..., 2] >= round(min_value * 255))
    )


@dataclass(frozen=True)
class ColourKeyDetector:
    """Connected components of key-coloured pixels, one class per key.

    Parameters
    ----------
    keys_bgr : mapping of str to (int, int, int)
        Class name -> key colour (BGR); class ids follow the mapping's order.
    hue_tol_deg : float
        Accepted hue distance from a key (deg); keep it below half the
        smallest hue gap between keys.
    min_saturation, min_value : float
        HSV thresholds in [0, 1]; the saturation threshold decides where a
        blurred edge ends.
    min_area_px : int
        Smallest component kept (px).
    open_px : int
        Side of the square opening kernel (px), 1 for none.

    Examples
    --------
    >>> img = np.full((40, 60, 3), 128, np.uint8)
    >>> img[10:30, 20:25] = (200, 40, 195)  # a magenta "person" 5 x 20 px
    >>> d = ColourKeyDetector()(img)
    >>> d.class_name, d.xyxy.tolist()
    (('person',), [[20.0, 10.0, 25.0, 30.0]])
    """

    keys_bgr: Mapping[str, tuple[int, int, int]] = field(default_factory=lambda: dict(DEFAULT_KEYS_BGR))
    hue_tol_deg: float = 15.0
    min_saturation: float = 0.5
    min_value: float = 0.15
    min_area_px: int = 6
    open_px: int = 1

    def __post_init__(self) -> None:
        if not self.keys_bgr:
            raise ValueError("keys_bgr must name at least one class")
        if not 0 < self.hue_tol_deg < 180:
            raise ValueError(f"hue_tol_deg must be in (0, 180), got {self.hue_tol_deg}")
        for name in ("min_saturation", "min_value"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")

    @property
    def class_names(self) -> tuple[str, ...]:
        """Class names in class-id order."""
        return tuple(self.keys_bgr)

    def __call__(self, image: np.ndarray, source_path: str | Path | None = None) -> Detections:
        """Detect key-coloured objects in a BGR image.

        Parameters
        ----------
        image : numpy.ndarray, shape (H, W, 3), uint8
            BGR colour image (OpenCV order); not modified.
        source_path : str or Path, optional
            Ignored (the :class:`~camrange.detect.Detector` protocol's argument).

        Returns
        -------
        Detections
            One box per component; ``confidence`` is the component's area over
            its box area (1 for a solid rectangle); empty if nothing matches.

        Raises
        ------
        CamrangeError
            If *image* is not an (H, W, 3) uint8 array.
        """
        img = np.asarray(image)
        if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
            raise CamrangeError(
                f"colour-key detection needs an (H, W, 3) uint8 BGR image, got {img.shape} {img.dtype}"
            )
        hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV_FULL)
        kernel = np.ones((self.open_px, self.open_px), np.uint8) if self.open_px > 1 else None
        boxes, scores, ids = [], [], []
        for class_id, key in enumerate(self.keys_bgr.values()):
            mask = key_mask(hsv, _hue_deg(key), self.hue_tol_deg, self.min_saturation, self.min_value)
            m8: np.ndarray = mask.astype(np.uint8)
            if kernel is not None:
                m8 = cv2.morphologyEx(m8, cv2.MORPH_OPEN, kernel)
            count, _, stats, _ = cv2.connectedComponentsWithStats(m8, connectivity=8)
            for s in stats[1:count]:
                left, top, w, h, area = (int(v) for v in s)
                if area < self.min_area_px:
                    continue
                boxes.append((left, top, left + w, top + h))
                scores.append(min(1.0, area / (w * h)))
                ids.append(class_id)
        if not boxes:
            return Detections.empty(self.class_names)
        return Detections(
            np.array(boxes, dtype=np.float64), np.array(scores), np.array(ids), self.class_names
        )

    detect = __call__


@dataclass(frozen=True)
class _Filtered:
    """A :class:`ColourKeyDetector` whose output is filtered by confidence and class."""

    detector: ColourKeyDetector
    confidence: float
    classes: tuple[str, ...] | None

    @property
    def class_names(self) -> tuple[str, ...]:
        """Class names in class-id order (the wrapped detector's)."""
        return self.detector.class_names

    def __call__(self, image_bgr: np.ndarray, source_path: str | Path | None = None) -> Detections:
        found = self.detector(image_bgr)
        found = found[found.confidence >= self.confidence]
        return found if self.classes is None else found.filter_classes(self.classes)


def colour_key_factory(
    argument: str = "",
    *,
    confidence: float = 0.0,
    classes: Sequence[str] | None = None,
    **options: Any,
) -> _Filtered:
    """Detector factory for ``make_detector("synth:")`` (:func:`camrange.detect.register_detector`).

    Parameters
    ----------
    argument : str
        Text after ``synth:``; empty, or ``hue_tol_deg=12,min_saturation=0.5`` style
        overrides of :class:`ColourKeyDetector`'s numeric parameters.
    confidence : float
        Minimum fill ratio (component area / box area) of a box.
    classes : sequence of str, optional
        Keep only these classes (names from :data:`DEFAULT_KEYS_BGR`).
    **options
        ``iou`` and ``input_size`` (network options) are accepted and ignored.

    Raises
    ------
    CamrangeError
        For an unknown class or a malformed *argument*.
    """
    params: dict[str, float] = {}
    for item in filter(None, (p.strip() for p in argument.split(","))):
        key, sep, value = item.partition("=")
        if not sep or key not in ("hue_tol_deg", "min_saturation", "min_value", "min_area_px", "open_px"):
            raise CamrangeError(f"synth detector: cannot read {item!r} (expected e.g. hue_tol_deg=12)")
        try:
            params[key] = int(value) if key in ("min_area_px", "open_px") else float(value)
        except ValueError as exc:
            raise CamrangeError(f"synth detector: {key} must be a number, got {value!r}") from exc
    try:
        detector = ColourKeyDetector(**params)  # type: ignore[arg-type]
    except ValueError as exc:
        raise CamrangeError(f"synth detector: {exc}") from exc
    if classes is not None:
        unknown = [c for c in classes if c not in detector.class_names]
        if unknown:
            raise CamrangeError(
                f"synth detector: unknown class {unknown[0]!r}; known: {', '.join(detector.class_names)}"
            )
    return _Filtered(detector, float(confidence), None if classes is None else tuple(classes))


def detect_colour_keys(image: np.ndarray, **options: float) -> Detections:
    """Detect with a :class:`ColourKeyDetector` built from *options* (see its parameters)."""
    return ColourKeyDetector(**options)(image)  # type: ignore[arg-type]
