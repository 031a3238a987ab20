"""Pictures of a sky view factor result: the classified fisheye with its grid, and a polar plot.

:func:`svf_picture` draws with OpenCV only (core dependency): the photo (or
a grey background) with the sky tinted, the rest of the circle darkened, the
image circle, the zenith rings and the azimuth sectors of a
:class:`~camrange.omni.svf.SvfResult`, and the SVF in a corner.
:func:`polar_sky_plot` needs matplotlib (extra ``plot``): the gap fraction of
every ring x sector cell on polar axes oriented like the image (azimuth
convention of :mod:`camrange.omni.svf`), zenith angle as the radius.
Neither changes the caller's arrays.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import cv2
import numpy as np

from camrange.errors import CamrangeError, require
from camrange.omni.lens import Lens
from camrange.omni.svf import SvfResult

__all__ = ["polar_sky_plot", "svf_picture"]

_SKY_BGR = np.array([255.0, 200.0, 60.0])  # sky tint
_NOT_SKY_BGR = np.array([40.0, 90.0, 40.0])  # not-sky tint (dark green)
_GRID_BGR = (0, 215, 255)  # rings and sectors (yellow, as hemispheR draws them)


def _image_angle(result: SvfResult, azimuth_deg: np.ndarray) -> np.ndarray:
    """Image-plane angle (rad, counter-clockwise as displayed from the right) of azimuths."""
    sign = -1.0 if result.azimuth_clockwise else 1.0
    return np.radians(result.azimuth_origin_deg + sign * np.asarray(azimuth_deg, dtype=np.float64))


def svf_picture(
    image: np.ndarray | None, sky_mask: np.ndarray, result: SvfResult, lens: Lens, alpha: float = 0.5
) -> np.ndarray:
    """The fisheye with the classification overlaid and the ring / sector grid drawn.

    Parameters
    ----------
    image : numpy.ndarray, shape (H, W, 3) BGR or (H, W) grey, uint8, or None
        Background; mid grey when None.
    sky_mask : numpy.ndarray, shape (H, W), bool
        The sky pixels that were counted.
    result : SvfResult
        Gives the circle, ring edges, sectors and azimuth convention.
    lens : Lens
        Lens of the result (ring radii ``R * rho(edge)``).
    alpha : float
        Opacity of the sky tint, in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (H, W, 3), uint8
        A new BGR picture.
    """
    mask = np.asarray(sky_mask, dtype=bool)
    h, w = mask.shape
    if image is None:
        base = np.full((h, w, 3), 128, dtype=np.uint8)
    else:
        img = np.asarray(image)
        if img.shape[:2] != (h, w):
            raise CamrangeError(f"picture: image {img.shape[1]}x{img.shape[0]} differs from the mask {w}x{h}")
        colour = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img[..., :3]
        base = np.ascontiguousarray(colour, dtype=np.uint8)
    cx, cy, cr = result.circle.as_tuple()
    y, x = np.ogrid[:h, :w]
    inside = (x - cx) ** 2 + (y - cy) ** 2 <= cr**2
    out = base.astype(np.float64)
    out[~inside] *= 0.35
    out[inside & ~mask] = 0.6 * out[inside & ~mask] + 0.4 * _NOT_SKY_BGR
    tinted = out[mask & inside]
    out[mask & inside] = (1.0 - alpha) * tinted + alpha * _SKY_BGR
    pic = np.clip(out, 0, 255).astype(np.uint8)

    thick = max(1, round(min(h, w) / 500))
    centre = (round(cx), round(cy))
    cv2.circle(pic, centre, round(cr), (255, 255, 255), thick, cv2.LINE_AA)
    edges = np.radians(result.ring_edges_deg)
    radii = cr * lens.radius(edges)
    for edge_deg, r in zip(result.ring_edges_deg, radii, strict=True):
        if np.isfinite(r) and r > 0:
            cv2.circle(pic, centre, round(float(r)), _GRID_BGR, thick, cv2.LINE_AA)
            cv2.putText(
                pic,
                f"{edge_deg:g}",
                (round(cx + r * 0.71) + 2, round(cy - r * 0.71) - 2),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.4 * thick,
                _GRID_BGR,
                thick,
                cv2.LINE_AA,
            )
    outer = float(np.nanmax(radii)) if np.isfinite(radii).any() else cr
    for angle in _image_angle(result, result.sector_edges_deg[:-1]):
        end = (round(cx + outer * math.cos(angle)), round(cy - outer * math.sin(angle)))
        cv2.line(pic, centre, end, _GRID_BGR, thick, cv2.LINE_AA)
    label = f"SVF {result.method} {result.svf:.3f}  openness {result.openness:.3f}"
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(pic, label, (8, 8 + 18 * thick), font, 0.6 * thick, (255, 255, 255), thick, cv2.LINE_AA)
    return pic


def polar_sky_plot(result: SvfResult, path: str | Path, title: str | None = None) -> Path:
    """Save a polar plot of the gap fraction per ring and sector (matplotlib, extra ``plot``).

    Parameters
    ----------
    result : SvfResult
    path : str or Path
        Output image (PNG, SVG, ... by extension).
    title : str, optional

    Returns
    -------
    Path
        *path*.

    Raises
    ------
    OptionalDependencyError
        Without matplotlib (``pip install 'camrange[plot]'``).
    """
    matplotlib = require("matplotlib", "plot", "the SVF polar plot")
    matplotlib.use("Agg", force=False)
    plt = require("matplotlib.pyplot", "plot", "the SVF polar plot")
    sub = 24  # sub-steps per sector, so that cells are drawn as arcs, not chords
    gap = np.ma.masked_invalid(np.repeat(np.asarray(result.gap_fraction, dtype=np.float64), sub, axis=1))
    edges = np.asarray(result.sector_edges_deg, dtype=np.float64)
    steps = [np.linspace(a, b, sub, endpoint=False) for a, b in itertools.pairwise(edges)]
    theta = np.radians(np.r_[np.concatenate(steps), edges[-1]])
    radius = np.asarray(result.ring_edges_deg, dtype=np.float64)
    fig = plt.figure(figsize=(5.5, 5.0))
    try:
        ax = fig.add_subplot(projection="polar")
        ax.set_theta_zero_location("E", offset=result.azimuth_origin_deg)
        ax.set_theta_direction(-1 if result.azimuth_clockwise else 1)
        top = max(0.05, float(gap.max() or 0.0))
        mesh = ax.pcolormesh(theta, radius, gap, cmap="Blues", vmin=0.0, vmax=top)
        ax.set_rlim(0, radius[-1])
        ax.set_rlabel_position(0)
        fig.colorbar(mesh, ax=ax, label="gap fraction (sky pixels)", shrink=0.8)
        ax.set_title(title or f"SVF ({result.method}) {result.svf:.3f}, openness {result.openness:.3f}")
        fig.savefig(str(path), dpi=110, bbox_inches="tight")
    finally:
        plt.close(fig)
    return Path(path)
