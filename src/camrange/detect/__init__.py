"""Object detection: the :class:`Detections` type and the detectors that produce it.

Every detector is a callable ``detector(image_bgr, source_path=None) ->
Detections`` (the :class:`Detector` protocol): *image_bgr* is an OpenCV
``(H, W, 3)`` uint8 image, *source_path* the file it came from (needed by
``labels:``, ignored by networks). Get one by name with :func:`make_detector`:

``None`` or ``"default"``
    the installed default ONNX model (``camrange models install``);
``"model.onnx"`` or ``"onnx:PATH"``
    an ONNX YOLO model (:class:`~camrange.detect.onnx_yolo.OnnxYoloDetector`);
``"model.cfg"`` or ``"darknet:PATH"``
    a Darknet cfg (weights beside it), converted once into the cache;
``"labels:DIR"`` or ``"labels:coco.json"``
    boxes read from label files (:class:`~camrange.detect.labels_detector.LabelsDetector`);
``"synth:"`` or ``"synth:hue_tol_deg=12,..."``
    the colour-key detector of synthetic scenes (:mod:`camrange.detect.colour_keys`);
``"PREFIX:ARG"``
    any detector registered with :func:`register_detector`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from camrange.detect.detections import Detections
from camrange.errors import CamrangeError

__all__ = [
    "Detections",
    "Detector",
    "DetectorFactory",
    "GuardedDetector",
    "detector_prefixes",
    "make_detector",
    "register_detector",
]


@runtime_checkable
class Detector(Protocol):
    """Anything that finds objects in an image.

    ``__call__(image_bgr, source_path=None) -> Detections`` with *image_bgr*
    of shape ``(H, W, 3)`` uint8 (BGR) and boxes in its pixels.
    """

    def __call__(self, image_bgr: np.ndarray, source_path: str | Path | None = None) -> Detections:
        """Detect objects in *image_bgr* (read from *source_path*, when known)."""
        ...


@runtime_checkable
class GuardedDetector(Detector, Protocol):
    """A detector that can enter a context manager around its inference alone.

    ``detect(image_bgr, inference_guard=None) -> Detections``; the measure
    pipeline passes a guard that keeps frame decoding off the cores while the
    network runs (:mod:`camrange.measure.readahead`).
    """

    def detect(
        self, image_bgr: np.ndarray, inference_guard: AbstractContextManager[object] | None = None
    ) -> Detections:
        """Detect objects, entering *inference_guard* around the network's run."""
        ...


#: ``factory(argument, **options) -> Detector``; *argument* is the text after ``PREFIX:``.
#: Options passed by :func:`make_detector`: ``confidence``, ``iou``, ``classes``,
#: ``input_size`` and any extra keywords; a factory must accept ``**options``.
DetectorFactory = Callable[..., Detector]

_REGISTRY: dict[str, DetectorFactory | str] = {}


def register_detector(prefix: str, factory: DetectorFactory | str) -> None:
    """Make ``"PREFIX:ARG"`` specs build a detector with *factory*.

    Parameters
    ----------
    prefix : str
        At least two characters (one letter would shadow Windows drive paths).
    factory : callable or str
        ``factory(argument: str, **options) -> Detector``, or ``"module:attribute"``
        naming it, imported on first use (keeps start-up fast and avoids cycles).

    Examples
    --------
    >>> register_detector("none", lambda arg, **options: (lambda image, path=None: Detections.empty()))
    >>> len(make_detector("none:")(np.zeros((4, 4, 3), np.uint8)))
    0
    """
    if len(prefix) < 2 or not prefix.isidentifier():
        raise ValueError(f"prefix: expected an identifier of 2+ characters, got {prefix!r}")
    _REGISTRY[prefix] = factory


def detector_prefixes() -> tuple[str, ...]:
    """The registered ``PREFIX:`` names."""
    return tuple(sorted(_REGISTRY))


def _resolve(factory: DetectorFactory | str) -> DetectorFactory:
    if callable(factory):
        return factory
    module, _, attr = factory.partition(":")
    return getattr(importlib.import_module(module), attr)


def _onnx_factory(argument: str, **options: Any) -> Detector:
    from camrange.detect.models import default_model_path
    from camrange.detect.onnx_yolo import OnnxYoloDetector

    path = Path(argument) if argument else default_model_path()
    return OnnxYoloDetector(path, **options)


def _darknet_factory(
    argument: str, weights: str | Path | None = None, names: str | Path | None = None, **options: Any
) -> Detector:
    from camrange.detect.models import cached_conversion
    from camrange.detect.onnx_yolo import OnnxYoloDetector

    return OnnxYoloDetector(cached_conversion(argument, weights, names), **options)


def _labels_factory(argument: str, **options: Any) -> Detector:
    from camrange.detect.labels_detector import LabelsDetector

    options.pop("iou", None)
    options.pop("input_size", None)
    if not argument:
        raise CamrangeError("labels detector: give the folder, e.g. --detector labels:path/to/labels")
    return LabelsDetector(argument, **options)


register_detector("onnx", _onnx_factory)
register_detector("darknet", _darknet_factory)
register_detector("labels", _labels_factory)
# the synthetic-scene colour-key detector, imported on first use of "synth:"
register_detector("synth", "camrange.detect.colour_keys:colour_key_factory")


def make_detector(
    spec: str | None = None,
    *,
    confidence: float = 0.25,
    iou: float = 0.45,
    classes: Sequence[str] | None = None,
    input_size: int | tuple[int, int] | None = None,
    **options: Any,
) -> Detector:
    """Build a detector from a spec string (see the module docstring for the forms).

    Parameters
    ----------
    spec : str or None
        ``None``/``"default"``, a ``.onnx`` or ``.cfg`` path, or ``PREFIX:ARG``.
    confidence : float
        Minimum confidence of a box.
    iou : float
        NMS IoU threshold (networks only).
    classes : sequence of str, optional
        Keep only these class names (an unknown name is a :class:`CamrangeError`).
    input_size : int or (int, int), optional
        Network input width and height for models with a free input size.
    **options
        Passed on to the factory (e.g. ``weights=``, ``names=`` for Darknet,
        ``label_format=`` for labels).

    Returns
    -------
    Detector

    Raises
    ------
    CamrangeError
        For an unknown spec or a missing file; ``default detector not
        installed: run 'camrange models install'`` when the default is absent.
    """
    common: dict[str, Any] = {"confidence": confidence, "classes": classes}
    net: dict[str, Any] = {"iou": iou, "input_size": input_size}
    text = "" if spec is None else str(spec).strip()
    if text in ("", "default"):
        return _onnx_factory("", **common, **net, **options)
    prefix, sep, argument = text.partition(":")
    if sep and prefix in _REGISTRY:
        return _resolve(_REGISTRY[prefix])(argument, **common, **net, **options)
    suffix = Path(text).suffix.lower()
    if suffix == ".onnx":
        return _onnx_factory(text, **common, **net, **options)
    if suffix == ".cfg":
        return _darknet_factory(text, **common, **net, **options)
    if Path(text).is_dir():
        raise CamrangeError(f"detector {text!r} is a folder; for label files use 'labels:{text}'")
    raise CamrangeError(
        f"unknown detector {text!r}: expected a .onnx or .cfg file, 'default', or one of "
        + ", ".join(f"'{p}:...'" for p in detector_prefixes())
    )
