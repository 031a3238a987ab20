"""camrange: distances from camera images.

Two published methods, implemented faithfully and then extended:

* monocular ranging of detected objects from a calibrated camera at a known
  height (ground-plane and known-size models, fused with uncertainties);
* measurements in 360-degree and fisheye images (projections, sky view
  factor, region measures, room dimensions from a panorama).

See the README for the architecture and the command-line interface.
"""

from __future__ import annotations

__all__ = ["__version__"]


def __getattr__(name: str) -> str:
    """``camrange.__version__``, read from the installed metadata when first asked for.

    Not at import: :mod:`importlib.metadata` takes 60 ms to load, the time in which
    a Ctrl-C at the console script's start printed a traceback
    (:mod:`camrange._console`).
    """
    if name != "__version__":
        raise AttributeError(f"module 'camrange' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        found = version("camrange")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        found = "0.0.0"
    globals()["__version__"] = found
    return found
