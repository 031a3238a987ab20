"""Sky view factor, gap fractions and canopy openness of a hemispherical sky mask.

Input: a boolean sky mask of an upward-looking fisheye image, the lens
(:class:`~camrange.omni.lens.Lens`) and the image circle
(:class:`~camrange.omni.lens.ImageCircle`). Each pixel centre inside the
circle is a direction: zenith angle ``theta`` from the lens mapping of its
distance to the centre, azimuth from its direction in the image.

Methods (:data:`SVF_METHODS`, the same names as ``camrange svf --method``):

``pixel``
    The 360-degree paper's SVF (shared/papers/vsvf-360-distance.txt, eq. 10
    and 26): sky pixels / all pixels in the circle, as a fraction (the paper
    multiplies by 100 %). Unweighted, so it depends on the lens and is not a
    physical quantity.
``cosine``
    The planar (horizontal-surface) sky view factor,
    ``SVF = (1/pi) * integral over sky of cos(theta) dOmega``: the fraction of
    the diffuse irradiance a horizontal surface receives from a uniform sky.
    Each pixel is weighted by its solid angle ``dOmega = sin(theta) /
    (R^2 rho(theta) rho'(theta))`` (pixel area 1 px^2, ``R`` the circle
    radius in px, ``rho`` the normalised lens radius) times ``cos(theta)/pi``;
    for an equidistant lens the weight is proportional to
    ``sin(theta) cos(theta) / theta`` (method.md, part B). Closed forms: a
    uniform horizon at elevation ``beta`` gives ``cos^2(beta)``; the centre of
    an infinite street canyon of height H and width W gives
    ``cos(atan(2H/W))`` (Oke 1981, Int. J. Climatol./J. Climatol. 1, 237).
``solid-angle``
    The spherical sky view factor, ``(1/2pi) * integral over sky of dOmega``,
    the fraction of the hemisphere's solid angle that is sky (``1 - sin(beta)``
    for a uniform horizon).
``steyn``
    Steyn's (1980, Atmosphere-Ocean 18, 254) annulus method:
    ``SVF = (1/2pi) sin(pi/2n) sum_i sin(pi(2i-1)/2n) alpha_i``, ``n`` annuli of
    equal zenith width over 0-90 degrees (``n`` = ``rings``), ``alpha_i`` the
    angular width of sky in annulus ``i``, measured as ``2 pi`` times its sky
    pixel fraction. Converges to ``cosine`` as ``n`` grows.

Directions below the horizon (``theta > 90`` deg, lenses wider than 180
degrees) do not count, and neither does any part of the hemisphere the image
does not show (beyond ``max_zenith_deg`` or off the image): unseen is not sky.
Every SVF is in [0, 1]; an empty sky gives 0.

Gap fractions (hemispheR's ``gapfrac_fisheye``): the sky pixel fraction in
each zenith ring x azimuth sector, rings of equal zenith width over
``[0, ring_max_deg]``. Canopy openness (hemispheR's DIFN, LAI-2200 manual
eq. 10-25): the ring means of the gap fraction weighted by
``sin(theta_i) cos(theta_i)`` at the ring centres.

**Azimuth convention.** Sector azimuths are angles in the image plane
measured from ``azimuth_origin_deg`` (0 = towards the image's right edge, 90
= towards its top edge) and increasing counter-clockwise as the image is
displayed (``azimuth_clockwise=False``). With the defaults (origin right,
counter-clockwise) the sectors are hemispheR 1.1.7's ``GF0_45 ... GF315_360``
as its code computes them (R raster y axis up, ``atan(dy/dx)`` quadrant by
quadrant). The table of shared/data/fisheye/REFERENCE.md is reproduced (to
0.003) by ``azimuth_origin_deg=270`` (image bottom), counter-clockwise: its
``GF0_45`` column is the default convention's 90-135 degree sector. Of the
eight candidates (origin right/top/left/bottom x either direction) only that
one matches; the others are 0.13-0.18 off (tests/omni/test_svf_hemispher.py).

**Binning.** ``binning="exact"`` bins each pixel by its exact zenith angle
(ring ``lo < theta <= hi``, the first ring including 0) and azimuth (sector
``lo <= a < hi``) from the given circle. ``binning="hemispher"`` reproduces
hemispheR to the pixel: centre = mean of the in-circle pixel coordinates,
radius ``rc`` = half the in-circle column extent rounded, pixel radius and
ring-edge radii ``rc * rho(edge)`` rounded to whole pixels (R's half-to-even
rounding), ring ``edge_i < r <= edge_i+1`` (the first including its inner
edge), sectors right-closed (``lo < a <= hi``, the first including 0).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np

from camrange.errors import CamrangeError, is_real_number
from camrange.omni.lens import ImageCircle, Lens

__all__ = [
    "BINNINGS",
    "SVF_METHODS",
    "Binning",
    "HemisphereGeometry",
    "SvfMethod",
    "SvfResult",
    "check_svf_options",
    "hemisphere_geometry",
    "sky_view_factor",
    "steyn_svf",
]

SvfMethod = Literal["cosine", "solid-angle", "pixel", "steyn"]
Binning = Literal["exact", "hemispher"]
BINNINGS: tuple[str, ...] = get_args(Binning)

_HALF_PI = math.pi / 2.0
_TABLE = 8193  # samples of the lens functions over rho in [0, 1]


@dataclass(frozen=True, eq=False)
class HemisphereGeometry:
    """Directions of the pixels inside the image circle (flattened, parallel arrays).

    Attributes
    ----------
    index : numpy.ndarray, shape (N,), int64
        Flat index ``row * W + col`` of each pixel (in the image, in the circle).
    x, y : numpy.ndarray, shape (N,), float64
        Pixel column, row.
    radius_px : numpy.ndarray, shape (N,)
        Distance from the circle centre (px).
    zenith : numpy.ndarray, shape (N,), rad
        Zenith angle (NaN where the lens does not reach the radius).
    image_angle : numpy.ndarray, shape (N,), rad in [0, 2 pi)
        Direction of the pixel from the centre, counter-clockwise as displayed
        from the image's right (the default azimuth convention).
    solid_angle_sr : numpy.ndarray, shape (N,)
        Solid angle of each pixel (sr) above the horizon; 0 below it.
    projected_solid_angle_sr : numpy.ndarray, shape (N,)
        ``integral of cos(theta) dOmega`` over each pixel (sr), ditto.
    shape : (int, int)
        Image ``(H, W)``.
    circle : ImageCircle
        The image circle the directions were computed for.
    lens : Lens
        The lens mapping they were computed with.
    """

    index: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius_px: np.ndarray
    zenith: np.ndarray
    image_angle: np.ndarray
    solid_angle_sr: np.ndarray
    projected_solid_angle_sr: np.ndarray
    shape: tuple[int, int]
    circle: ImageCircle
    lens: Lens

    def check_matches(self, shape: tuple[int, ...], circle: ImageCircle, lens: Lens) -> None:
        """Raise :class:`CamrangeError` unless this geometry was computed for *shape*, *circle*, *lens*.

        Lenses match by their mapping (projection, ``max_zenith_deg``,
        coefficients); the :attr:`Lens.name` label does not matter.
        """
        if self.shape != tuple(shape):
            raise CamrangeError(f"geometry is for a {self.shape} image, the mask is {tuple(shape)}")
        if self.circle != circle:
            raise CamrangeError(
                f"geometry is for the image circle {self.circle.as_tuple()}, "
                f"not the circle given, {circle.as_tuple()}: "
                "compute it with hemisphere_geometry for that circle"
            )
        if _mapping(self.lens) != _mapping(lens):
            raise CamrangeError(
                f"geometry is for the lens {_describe(self.lens)}, not the lens given, {_describe(lens)}: "
                "compute it with hemisphere_geometry for that lens"
            )

    @property
    def above_horizon(self) -> np.ndarray:
        """(N,) bool: a direction with zenith <= 90 degrees."""
        return np.nan_to_num(self.zenith, nan=np.inf) <= _HALF_PI + 1e-12


def _mapping(lens: Lens) -> tuple[str, float, tuple[float, ...]]:
    return (lens.projection, float(lens.max_zenith_deg), tuple(float(a) for a in lens.coefficients))


def _describe(lens: Lens) -> str:
    return f"{lens.name} to {lens.max_zenith_deg:g} deg"


def _azimuth(dx: np.ndarray, dy_down: np.ndarray, origin_deg: float, clockwise: bool) -> np.ndarray:
    """Azimuth (rad, [0, 2 pi)) of image offsets in the module convention."""
    a = np.arctan2(-dy_down, dx) - math.radians(origin_deg)
    if clockwise:
        a = -a
    return np.mod(a, 2.0 * math.pi)


def hemisphere_geometry(shape: tuple[int, int], circle: ImageCircle, lens: Lens) -> HemisphereGeometry:
    """Zenith, azimuth and solid angle of every pixel inside the image circle.

    Parameters
    ----------
    shape : (int, int)
        Image ``(H, W)``.
    circle : ImageCircle
        Must have its centre on the image (it may extend past it).
    lens : Lens

    Returns
    -------
    HemisphereGeometry

    Examples
    --------
    >>> from camrange.omni.lens import Lens
    >>> g = hemisphere_geometry((101, 101), ImageCircle(50, 50, 50.5), Lens("equidistant"))
    >>> round(float(g.projected_solid_angle_sr.sum()), 3)  # integral of cos(theta) dOmega = pi
    3.141
    >>> round(float(g.solid_angle_sr.sum()), 2)  # 2 pi less what falls between the lattice and the circle
    6.26
    """
    h, w = int(shape[0]), int(shape[1])
    circle.check_in_image(w, h)
    cx, cy, cr = circle.as_tuple()
    x0, x1 = max(0, math.floor(cx - cr)), min(w - 1, math.ceil(cx + cr))
    y0, y1 = max(0, math.floor(cy - cr)), min(h - 1, math.ceil(cy + cr))
    gy, gx = np.ogrid[y0 : y1 + 1, x0 : x1 + 1]
    r2 = (gx - circle.x_px) ** 2 + (gy - circle.y_px) ** 2
    with np.errstate(over="ignore"):  # a circle of 1e300 px: every pixel is inside
        rows, cols = np.nonzero(r2 <= np.float64(circle.radius_px) ** 2)
    x, y = (cols + x0).astype(np.float64), (rows + y0).astype(np.float64)
    dx, dy = x - circle.x_px, y - circle.y_px
    r = np.hypot(dx, dy)
    rho = r / circle.radius_px
    # Zenith of each pixel centre from a dense table of the lens inverse (smooth in rho). The
    # pixel weights are exact integrals over the pixel's radial extent [r - 1/2, r + 1/2] (clamped
    # to the circle) of the cumulative solid angle C(t) = 2 pi (1 - cos t) and projected solid
    # angle P(t) = pi sin^2 t within zenith t (capped at 90 deg), shared over the annulus area:
    # weight = (C(b) - C(a)) / (pi ((r + 1/2)^2 - max(r - 1/2, 0)^2)). This equals
    # sin(t) / (R^2 rho rho'(t)) per px^2 for smooth lenses and stays finite where rho' -> 0
    # (orthographic at the horizon), where the midpoint rule would not.
    rho_tab = np.linspace(0.0, 1.0, _TABLE)
    z_tab = lens.zenith(rho_tab)
    reach = np.isfinite(z_tab)
    if reach.any():
        rho_ok, z_ok = rho_tab[reach], z_tab[reach]
        zenith = np.where(rho <= rho_ok[-1], np.interp(rho, rho_ok, z_ok), np.nan)
        t_cap = np.minimum(z_ok, _HALF_PI)
        inner = np.maximum(r - 0.5, 0.0)
        outer = np.minimum(r + 0.5, circle.radius_px)
        area = math.pi * ((r + 0.5) ** 2 - inner**2)
        ra, rb = inner / circle.radius_px, outer / circle.radius_px
        cum_solid = 2.0 * math.pi * (1.0 - np.cos(t_cap))
        cum_proj = math.pi * np.sin(t_cap) ** 2
        omega = (np.interp(rb, rho_ok, cum_solid) - np.interp(ra, rho_ok, cum_solid)) / area
        projected = (np.interp(rb, rho_ok, cum_proj) - np.interp(ra, rho_ok, cum_proj)) / area
    else:
        zenith = np.full_like(rho, np.nan)
        omega = projected = np.zeros_like(rho)
    return HemisphereGeometry(
        index=(rows + y0).astype(np.int64) * w + (cols + x0),
        x=x,
        y=y,
        radius_px=r,
        zenith=zenith,
        image_angle=_azimuth(dx, dy, 0.0, False),
        solid_angle_sr=omega,
        projected_solid_angle_sr=projected,
        shape=(h, w),
        circle=circle,
        lens=lens,
    )


# -- the SVF methods: (sky (N,) bool, geometry, rings) -> SVF ------------------------------


def _pixel(sky: np.ndarray, g: HemisphereGeometry, rings: int) -> float:
    """The paper's eq. 10/26: sky pixels / pixels in the circle (above the horizon)."""
    above = g.above_horizon
    n = int(above.sum())
    return float(np.count_nonzero(sky & above) / n) if n else 0.0


def _cosine(sky: np.ndarray, g: HemisphereGeometry, rings: int) -> float:
    """(1/pi) * sum over sky pixels of cos(theta) dOmega."""
    return float(np.sum(g.projected_solid_angle_sr[sky]) / math.pi)


def _solid_angle(sky: np.ndarray, g: HemisphereGeometry, rings: int) -> float:
    """(1/2pi) * sum over sky pixels of dOmega."""
    return float(np.sum(g.solid_angle_sr[sky]) / (2.0 * math.pi))


def steyn_svf(sky_fraction: np.ndarray) -> float:
    """Steyn's (1980) annulus formula from the sky fraction of each of n annuli.

    Parameters
    ----------
    sky_fraction : array_like, shape (n,)
        ``alpha_i / 2 pi`` of annuli ``i = 1..n`` of equal zenith width over
        0-90 degrees, innermost first; NaN (an annulus with no pixel) counts as 0.

    Returns
    -------
    float
        ``sin(pi/2n) * sum_i sin(pi(2i-1)/2n) * f_i``.

    Examples
    --------
    >>> round(steyn_svf(np.ones(7)), 12)  # open sky
    1.0
    >>> round(steyn_svf(np.array([1.0, 0.0])), 4)  # sky down to 45 deg: cos^2(45)
    0.5

    Raises
    ------
    CamrangeError
        Not a 1-D array of at least one fraction, or a fraction outside [0, 1].
    """
    f = np.asarray(sky_fraction, dtype=np.float64)
    if f.ndim != 1 or f.size == 0:
        raise CamrangeError(
            f"sky_fraction must be a 1-D array of n >= 1 annulus fractions, got shape {f.shape}"
        )
    bad = ~np.isnan(f) & ~((f >= 0.0) & (f <= 1.0))
    if bad.any():
        raise CamrangeError(
            f"sky_fraction must be fractions in [0, 1] (or NaN), "
            f"got {f[bad][0]:g} for annulus {int(np.argmax(bad)) + 1}"
        )
    f = np.nan_to_num(f, nan=0.0)
    n = f.size
    i = np.arange(1, n + 1)
    return float(math.sin(math.pi / (2 * n)) * np.sum(np.sin(math.pi * (2 * i - 1) / (2 * n)) * f))


def _steyn(sky: np.ndarray, g: HemisphereGeometry, rings: int) -> float:
    edges = np.linspace(0.0, _HALF_PI, rings + 1)
    z = np.nan_to_num(g.zenith, nan=np.inf)
    ring = np.clip(np.searchsorted(edges, z, side="left") - 1, 0, None)
    ok = z <= _HALF_PI + 1e-12
    count = np.bincount(ring[ok], minlength=rings)[:rings]
    hits = np.bincount(ring[ok], weights=sky[ok], minlength=rings)[:rings]
    with np.errstate(invalid="ignore", divide="ignore"):
        return steyn_svf(hits / count)


_MethodFn = Callable[[np.ndarray, HemisphereGeometry, int], float]
SVF_METHODS: Mapping[str, _MethodFn] = {
    "cosine": _cosine,
    "solid-angle": _solid_angle,
    "pixel": _pixel,
    "steyn": _steyn,
}
"""Sky view factor methods by name (the ``--method`` choices)."""


# -- gap fractions ---------------------------------------------------------------------------


def _bins_exact(g: HemisphereGeometry, lens: Lens, ring_edges: np.ndarray, sectors: int, origin, cw):
    z = np.nan_to_num(g.zenith, nan=np.inf)
    ring = np.searchsorted(ring_edges, z, side="left") - 1
    ring[z <= ring_edges[0]] = 0
    a = np.mod((-1.0 if cw else 1.0) * (g.image_angle - math.radians(origin)), 2.0 * math.pi)
    sector = np.minimum((a / (2 * math.pi / sectors)).astype(np.int64), sectors - 1)
    return ring, sector


def _bins_hemispher(g: HemisphereGeometry, lens: Lens, ring_edges: np.ndarray, sectors: int, origin, cw):
    cx, cy = g.x.mean(), g.y.mean()
    rc = float(np.rint((g.x.max() - g.x.min()) / 2.0))
    r = np.rint(np.hypot(g.x - cx, g.y - cy))
    edges_px = np.rint(rc * lens.radius(ring_edges))
    ring = np.searchsorted(edges_px, r, side="left") - 1
    ring[r == edges_px[0]] = 0
    a = np.degrees(_azimuth(g.x - cx, g.y - cy, origin, cw))
    width = 360.0 / sectors
    sector = np.clip(np.ceil(a / width).astype(np.int64) - 1, 0, sectors - 1)
    return ring, sector


def _gap_fraction(sky, ring, sector, rings, sectors) -> np.ndarray:
    ok = (ring >= 0) & (ring < rings)
    cell = ring[ok] * sectors + sector[ok]
    count = np.bincount(cell, minlength=rings * sectors).astype(np.float64)
    hits = np.bincount(cell, weights=sky[ok], minlength=rings * sectors)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (hits / count).reshape(rings, sectors)


def _openness(gap_fraction: np.ndarray, ring_edges: np.ndarray) -> float:
    centre = (ring_edges[:-1] + ring_edges[1:]) / 2.0
    w = np.sin(centre) * np.cos(centre)
    with np.errstate(invalid="ignore"):
        means = np.array([np.nanmean(row) if np.isfinite(row).any() else np.nan for row in gap_fraction])
    ok = np.isfinite(means) & (w > 0)
    if not ok.any():
        return 0.0
    return float(np.clip(np.sum(means[ok] * w[ok]) / np.sum(w[ok]), 0.0, 1.0))


# -- the result -------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SvfResult:
    """Sky view factor of one hemispherical image.

    Attributes
    ----------
    svf : float
        Sky view factor by ``method``, in [0, 1].
    method : str
        A key of :data:`SVF_METHODS`.
    gap_fraction : numpy.ndarray, shape (rings, sectors)
        Sky pixel fraction per zenith ring (rows, innermost first) and azimuth
        sector (columns, in the azimuth convention); NaN for a cell with no pixel.
    ring_edges_deg : numpy.ndarray, shape (rings + 1,)
        Zenith angles of the ring edges (deg).
    sector_edges_deg : numpy.ndarray, shape (sectors + 1,)
        Azimuths of the sector edges (deg), 0..360.
    openness : float
        Canopy openness (hemispheR's DIFN as a fraction), in [0, 1].
    n_pixels : int
        Pixels in the circle, on the image and above the horizon.
    n_sky_pixels : int
        Of those, the sky pixels.
    svf_by_method : dict of str to float
        Every method's SVF, for comparison.
    observed_fraction : float
        Share of the image circle's view above the horizon that lies on the
        image, by projected (cosine-weighted) solid angle, in [0, 1]: the cosine
        SVF of an all-sky mask. 1 (to a pixel's discretisation) for a whole
        circle, less where the image border cuts it. The part off the
        image counts as obstructed in the cosine and solid-angle SVF; the pixel
        and Steyn methods average over what is on the image.
    circle : ImageCircle
    lens : str
        :attr:`Lens.name`.
    azimuth_origin_deg : float
    azimuth_clockwise : bool
    binning : str
    """

    svf: float
    method: str
    gap_fraction: np.ndarray
    ring_edges_deg: np.ndarray
    sector_edges_deg: np.ndarray
    openness: float
    n_pixels: int
    n_sky_pixels: int
    svf_by_method: dict[str, float]
    observed_fraction: float
    circle: ImageCircle
    lens: str
    azimuth_origin_deg: float
    azimuth_clockwise: bool
    binning: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON keys of ``camrange svf --json``, as plain JSON values.

        The attribute names are the keys; arrays become (nested) lists and NaN
        (a gap-fraction cell with no pixel) becomes ``None``, so that
        ``json.dumps(r.to_dict())`` is strict JSON.
        """
        return {
            "svf": _json_float(self.svf),
            "method": self.method,
            "gap_fraction": _json_list(self.gap_fraction),
            "ring_edges_deg": _json_list(self.ring_edges_deg),
            "sector_edges_deg": _json_list(self.sector_edges_deg),
            "openness": _json_float(self.openness),
            "n_pixels": self.n_pixels,
            "n_sky_pixels": self.n_sky_pixels,
            "svf_by_method": {k: _json_float(v) for k, v in self.svf_by_method.items()},
            "observed_fraction": _json_float(self.observed_fraction),
            "circle": dict(zip(("x_px", "y_px", "radius_px"), self.circle.as_tuple(), strict=True)),
            "lens": self.lens,
            "azimuth_origin_deg": self.azimuth_origin_deg,
            "azimuth_clockwise": self.azimuth_clockwise,
            "binning": self.binning,
        }


def _json_float(value: float) -> float | None:
    """A finite float as itself, NaN and infinities as ``None`` (JSON null)."""
    value = float(value)
    return value if math.isfinite(value) else None


def _json_list(array: np.ndarray) -> list[Any]:
    """A float array as nested lists of :func:`_json_float` values."""
    return _nulls(np.asarray(array, dtype=np.float64).tolist())


def _nulls(values: list[Any]) -> list[Any]:
    return [_nulls(v) if isinstance(v, list) else _json_float(v) for v in values]


#: The most rings or sectors a gap-fraction table takes (a 1-degree grid is 90 x 360;
#: 10^7 rings ran for minutes, 2^64 overflowed).
MAX_CELLS_PER_AXIS = 3600


def _whole(name: str, value: int) -> int:
    """*value* as an int in ``[1, MAX_CELLS_PER_AXIS]`` (``7.0`` is 7); TypeError if not a number."""
    if not is_real_number(value):
        raise TypeError(
            f"{name} must be a whole number from 1 to {MAX_CELLS_PER_AXIS}, "
            f"got {type(value).__name__} {value!r}"
        )
    if not math.isfinite(value) or int(value) != value or not 1 <= value <= MAX_CELLS_PER_AXIS:
        raise CamrangeError(f"{name} must be a whole number from 1 to {MAX_CELLS_PER_AXIS}, got {value!r}")
    return int(value)


def _degrees(name: str, value: object) -> float:
    """*value* as a float number of degrees; TypeError naming *name* if not a number (a str, a bool)."""
    if not is_real_number(value):
        raise TypeError(f"{name} must be a number of degrees, got {type(value).__name__} {value!r}")
    return float(value)


def check_svf_options(
    lens: Lens,
    method: str = "cosine",
    rings: int = 7,
    sectors: int = 8,
    ring_max_deg: float | None = None,
    binning: str = "exact",
    azimuth_origin_deg: float = 0.0,
) -> tuple[int, int, float]:
    """Check :func:`sky_view_factor`'s options without an image (a batch checks them once).

    Parameters
    ----------
    lens, method, rings, sectors, ring_max_deg, binning, azimuth_origin_deg
        As :func:`sky_view_factor` takes them.

    Returns
    -------
    rings, sectors : int
    ring_max_deg : float
        The outer ring edge (deg), its default resolved.

    Raises
    ------
    CamrangeError
        Naming the first bad option.
    TypeError
        If *rings*, *sectors*, *ring_max_deg* or *azimuth_origin_deg* is not a number
        (a str, a bool), naming it.
    """
    if method not in SVF_METHODS:
        raise CamrangeError(f"method must be one of {', '.join(SVF_METHODS)}, got {method!r}")
    if binning not in BINNINGS:
        raise CamrangeError(f"binning must be one of {', '.join(BINNINGS)}, got {binning!r}")
    rings, sectors = _whole("rings", rings), _whole("sectors", sectors)
    if not math.isfinite(_degrees("azimuth_origin_deg", azimuth_origin_deg)):
        raise CamrangeError(f"azimuth_origin_deg must be finite, got {azimuth_origin_deg}")
    top = min(lens.max_zenith_deg, 90.0) if ring_max_deg is None else _degrees("ring_max_deg", ring_max_deg)
    if not math.isfinite(top) or not 0.0 < top <= lens.max_zenith_deg + 1e-9:
        raise CamrangeError(f"ring_max_deg must be in (0, {lens.max_zenith_deg:g}], got {ring_max_deg}")
    return rings, sectors, top


def sky_view_factor(
    sky_mask: np.ndarray,
    lens: Lens,
    circle: ImageCircle,
    method: SvfMethod = "cosine",
    rings: int = 7,
    sectors: int = 8,
    ring_max_deg: float | None = None,
    binning: Binning = "exact",
    azimuth_origin_deg: float = 0.0,
    azimuth_clockwise: bool = False,
    geometry: HemisphereGeometry | None = None,
) -> SvfResult:
    """Sky view factor, gap fractions and openness of a hemispherical sky mask.

    Parameters
    ----------
    sky_mask : numpy.ndarray, shape (H, W), bool (or 0/non-0)
        True where the pixel shows sky (or virtual sky). A number mask counts
        every non-0 value as sky (0.5 and -1 too: threshold a probability
        map first); NaN is refused, and so is a mask of str or objects.
    lens : Lens
        Radial mapping; ``lens.max_zenith_deg`` is the zenith at the circle edge.
    circle : ImageCircle
        Image circle, centre on the image.
    method : {"cosine", "solid-angle", "pixel", "steyn"}
        Which SVF goes into ``svf`` (all are in ``svf_by_method``).
    rings : int
        Zenith rings of the gap fraction table, and Steyn's annuli ``n``
        (those always span 0-90 degrees).
    sectors : int
        Azimuth sectors.
    ring_max_deg : float, optional
        Outer zenith of the gap fraction rings (deg), in (0, max_zenith_deg];
        ``min(max_zenith_deg, 90)`` by default.
    binning : {"exact", "hemispher"}
        Pixel binning of the gap fractions (module docstring).
    azimuth_origin_deg : float
        Image-plane angle of the first sector's start (deg; 0 = image right,
        90 = image top).
    azimuth_clockwise : bool
        Sectors increase clockwise as displayed (default counter-clockwise).
    geometry : HemisphereGeometry, optional
        ``hemisphere_geometry(sky_mask.shape, circle, lens)`` computed once for
        many masks of the same camera (it is most of the work). It must be for
        this mask's shape, *circle* and *lens*: one computed for another is
        refused, not used in their place.

    Returns
    -------
    SvfResult

    Raises
    ------
    CamrangeError
        Non-2-D mask, a NaN in the mask, unknown method or binning, bad ring/sector counts or
        ``ring_max_deg``, NaN parameters, a circle centre off the image, a
        *geometry* for another image size, circle or lens.
    TypeError
        A mask that is not bool or numbers (str, object), or a count or angle that is
        not a number (:func:`check_svf_options`).

    Examples
    --------
    >>> from camrange.omni.lens import Lens
    >>> n = 401
    >>> circle = ImageCircle((n - 1) / 2, (n - 1) / 2, n / 2)
    >>> y, x = np.mgrid[:n, :n]
    >>> sky = np.hypot(x - circle.x_px, y - circle.y_px) <= circle.radius_px / 2  # equidistant: zenith <= 45
    >>> r = sky_view_factor(sky, Lens("equidistant"), circle)
    >>> round(r.svf, 2), round(r.svf_by_method["solid-angle"], 3)  # cos^2(45), 1 - sin(45)
    (0.5, 0.293)
    """
    mask = np.asarray(sky_mask)
    if mask.dtype.kind not in "biuf":  # "0" is a non-0 value: a str mask was all sky
        raise TypeError(
            f"sky_mask must be a bool or number mask (0: not sky, non-0: sky), got an array of {mask.dtype}"
        )
    if mask.ndim != 2:
        raise CamrangeError(f"sky_mask must be a 2-D (H, W) mask, got shape {mask.shape}")
    if np.issubdtype(mask.dtype, np.inexact) and np.isnan(mask).any():
        raise CamrangeError(
            f"sky_mask has {int(np.isnan(mask).sum())} NaN pixels: a mask is 0 (not sky) or non-0 (sky), "
            "with no NaN (mark unknown pixels 0: unseen is not sky)"
        )
    rings, sectors, top = check_svf_options(
        lens, method, rings, sectors, ring_max_deg, binning, azimuth_origin_deg
    )
    if geometry is None:
        geometry = hemisphere_geometry(mask.shape, circle, lens)
    else:
        geometry.check_matches(mask.shape, circle, lens)
    sky = (mask.reshape(-1) != 0)[geometry.index] & np.isfinite(geometry.zenith)
    by_method = {name: float(np.clip(fn(sky, geometry, rings), 0.0, 1.0)) for name, fn in SVF_METHODS.items()}

    ring_edges_deg = np.linspace(0.0, top, rings + 1)
    ring_edges = np.radians(ring_edges_deg)
    if geometry.index.size == 0:
        gap = np.full((rings, sectors), np.nan)
    else:
        bins = _bins_hemispher if binning == "hemispher" else _bins_exact
        ring, sector = bins(geometry, lens, ring_edges, sectors, azimuth_origin_deg, azimuth_clockwise)
        gap = _gap_fraction(sky, ring, sector, rings, sectors)
    above = geometry.above_horizon
    # cosine-weighted, as the default SVF weighs directions (and exact to a pixel for every
    # lens: plain solid angle loses 2 % at an orthographic lens's horizon, squeezed into the rim)
    cap_sr = math.pi * math.sin(math.radians(min(lens.max_zenith_deg, 90.0))) ** 2
    observed = float(np.clip(np.sum(geometry.projected_solid_angle_sr[above]) / cap_sr, 0.0, 1.0))
    return SvfResult(
        svf=by_method[method],
        method=method,
        gap_fraction=gap,
        ring_edges_deg=ring_edges_deg,
        sector_edges_deg=np.linspace(0.0, 360.0, sectors + 1),
        openness=_openness(gap, ring_edges),
        n_pixels=int(above.sum()),
        n_sky_pixels=int((sky & above).sum()),
        svf_by_method=by_method,
        observed_fraction=observed,
        circle=circle,
        lens=lens.name,
        azimuth_origin_deg=float(azimuth_origin_deg),
        azimuth_clockwise=bool(azimuth_clockwise),
        binning=binning,
    )
