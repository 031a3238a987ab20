"""Fisheye lens mappings for hemispherical images: zenith angle <-> normalised radius.

A hemispherical (upward-looking) fisheye photo shows the sky as a disc: the
image circle of radius ``R`` px centred on ``(x, y)``. A direction at zenith
angle ``theta`` lands at radius ``r = R * rho(theta)``, where ``rho`` is the
*normalised radius* of the lens, ``rho(max_zenith) = 1`` for the closed-form
projections (the circle edge is the largest zenith angle in view, hemispheR's
``maxVZA``).

* closed forms (the unit-focal mappings of :mod:`camrange.camera.fisheye`):
  ``rho = g(theta) / g(max_zenith)`` with ``g`` = ``theta`` (equidistant),
  ``2 sin(theta/2)`` (equisolid), ``2 tan(theta/2)`` (stereographic),
  ``sin(theta)`` (orthographic);
* polynomial lenses ``poly:a1,a2,a3,...``: ``rho = a1 x + a2 x^2 + a3 x^3 + ...``
  with ``x = theta / max_zenith`` (the form of Pekin & Macfarlane 2009, Remote
  Sensing 1, 1298, doi:10.3390/rs1041298, used by hemispheR);
* named lenses (:data:`NAMED_LENSES`): the calibrated polynomials of Pekin &
  Macfarlane as hemispheR 1.1.7 lists them, e.g. Nikon FC-E8
  ``rho = 1.06 x + 0.00498 x^2 - 0.0639 x^3``.

The derivative ``drho/dtheta`` gives the per-pixel solid angle used by the
sky view factor (:mod:`camrange.omni.svf`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from camrange.camera.fisheye import angle_of_radius, radius_of_angle
from camrange.errors import CamrangeError, is_real_number, plain_number

__all__ = ["LENS_PROJECTIONS", "NAMED_LENSES", "ImageCircle", "Lens", "LensProjection", "parse_lens"]

LensProjection = Literal["equidistant", "equisolid", "stereographic", "orthographic", "poly"]
LENS_PROJECTIONS: tuple[str, ...] = get_args(LensProjection)

#: Calibrated lens polynomials ``(a1, a2, a3)`` in ``x = theta / max_zenith``
#: (Pekin & Macfarlane 2009, as listed in hemispheR 1.1.7's ``gapfrac_fisheye``).
NAMED_LENSES: dict[str, tuple[float, ...]] = {
    "fc-e8": (1.06, 0.00498, -0.0639),
    "nikkor-10.5": (1.13, 0.00798, -0.138),
    "sigma-4.5": (1.12, 0.00598, -0.178),
}

_DERIVATIVE: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "equidistant": lambda t: np.ones_like(t),
    "equisolid": lambda t: np.cos(t / 2.0),
    "stereographic": lambda t: 1.0 / np.cos(t / 2.0) ** 2,
    "orthographic": np.cos,
}


@dataclass(frozen=True)
class Lens:
    """The radial mapping of a hemispherical fisheye lens.

    Parameters
    ----------
    projection : {"equidistant", "equisolid", "stereographic", "orthographic", "poly"}
    max_zenith_deg : float
        Zenith angle at the edge of the image circle (deg), in (0, 180]
        (at most 90 for orthographic). 90 for a 180-degree fisheye.
    coefficients : tuple of float
        Polynomial coefficients ``(a1, a2, ...)`` of ``rho(x)``,
        ``x = theta / max_zenith``, for ``projection="poly"``; empty otherwise.
    name : str
        Label for output (``"fc-e8"``, ``"poly:1,0,0"``, ``"equidistant"``).

    Raises
    ------
    CamrangeError
        For a non-finite or out-of-range ``max_zenith_deg``, coefficients on a
        closed-form projection, or a polynomial that does not increase on
        ``[0, max_zenith]``.
    TypeError
        If ``max_zenith_deg`` is not a number (a str, a bool).

    Examples
    --------
    >>> lens = Lens("equidistant", 90.0)
    >>> float(lens.radius(np.radians(45.0)))
    0.5
    >>> round(float(np.degrees(parse_lens("fc-e8").zenith(0.5))), 3)  # FC-E8 at half radius
    42.946
    """

    projection: LensProjection
    max_zenith_deg: float = 90.0
    coefficients: tuple[float, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        if self.projection not in LENS_PROJECTIONS:
            raise CamrangeError(
                f"lens projection must be one of {', '.join(LENS_PROJECTIONS)}, got {self.projection!r}"
            )
        limit = 90.0 if self.projection == "orthographic" else 180.0
        object.__setattr__(self, "max_zenith_deg", plain_number(self.max_zenith_deg))  # np.array(90.0) too
        if not is_real_number(self.max_zenith_deg):
            raise TypeError(
                f"max_zenith_deg must be a number of degrees, got "
                f"{type(self.max_zenith_deg).__name__} {self.max_zenith_deg!r}"
            )
        if not math.isfinite(self.max_zenith_deg) or not 0.0 < self.max_zenith_deg <= limit:
            raise CamrangeError(
                f"max_zenith_deg must be in (0, {limit:g}] for {self.projection}, got {self.max_zenith_deg}"
            )
        if self.projection == "poly":
            c = np.asarray(self.coefficients, dtype=np.float64)
            if c.size == 0 or not np.all(np.isfinite(c)):
                raise CamrangeError(f"poly lens needs finite coefficients, got {self.coefficients}")
            x = np.linspace(0.0, 1.0, 1001)
            if np.any(np.polyval(np.polyder(self._poly()), x) <= 0):
                raise CamrangeError(
                    f"poly lens {self.coefficients} does not increase on [0, max_zenith]: "
                    "the radius must grow with the zenith angle"
                )
        elif self.coefficients:
            raise CamrangeError("coefficients apply only to the 'poly' lens projection")
        if not self.name:
            label = (
                "poly:" + ",".join(f"{a:g}" for a in self.coefficients)
                if self.projection == "poly"
                else self.projection
            )
            object.__setattr__(self, "name", label)

    @property
    def max_zenith(self) -> float:
        """Zenith angle at the circle edge (rad)."""
        return math.radians(self.max_zenith_deg)

    def _g_max(self) -> float:
        """Unit-focal radius of the circle edge (closed-form projections)."""
        return float(radius_of_angle(self.projection, np.asarray(self.max_zenith)))

    def _poly(self) -> np.ndarray:
        """``numpy.polyval`` coefficients (highest power first, constant 0)."""
        return np.array([*self.coefficients[::-1], 0.0], dtype=np.float64)

    def radius(self, zenith: np.ndarray) -> np.ndarray:
        """Normalised radius ``rho`` (1 = circle edge for closed forms) of zenith angles (rad).

        Parameters
        ----------
        zenith : array_like, any shape, rad

        Returns
        -------
        numpy.ndarray, same shape
            ``rho`` >= 0; NaN where *zenith* is NaN or negative (no direction has a
            negative zenith angle: as :meth:`zenith` gives NaN for a negative radius).

        Examples
        --------
        >>> Lens("equidistant", 90.0).radius(np.radians([-45.0, 45.0])).tolist()
        [nan, 0.5]
        """
        t = np.asarray(zenith, dtype=np.float64)
        if self.projection == "poly":
            rho = np.polyval(self._poly(), t / self.max_zenith)
        else:
            rho = radius_of_angle(self.projection, t) / self._g_max()
        return np.where(t >= 0, rho, np.nan)[()]  # a number in, a number out

    def radius_derivative(self, zenith: np.ndarray) -> np.ndarray:
        """``d rho / d theta`` (per rad) at zenith angles (rad), for the per-pixel solid angle.

        NaN where *zenith* is NaN or negative, as :meth:`radius`.
        """
        t = np.asarray(zenith, dtype=np.float64)
        if self.projection == "poly":
            slope = np.polyval(np.polyder(self._poly()), t / self.max_zenith) / self.max_zenith
        else:
            slope = _DERIVATIVE[self.projection](t) / self._g_max()
        return np.where(t >= 0, slope, np.nan)[()]

    def zenith(self, radius: np.ndarray) -> np.ndarray:
        """Zenith angle (rad) of normalised radii ``rho`` (inverse of :meth:`radius`).

        Parameters
        ----------
        radius : array_like, any shape
            ``rho`` = pixel distance from the circle centre / circle radius.

        Returns
        -------
        numpy.ndarray, same shape, rad
            NaN where the lens does not reach *radius* (negative, NaN, or past
            the largest radius the mapping can represent).
        """
        rho = np.asarray(radius, dtype=np.float64)
        if self.projection == "poly":
            return self._poly_zenith(rho)
        g_max = self._g_max()
        with np.errstate(invalid="ignore"):
            t = angle_of_radius(self.projection, rho * g_max)
        return np.where(rho >= 0, t, np.nan)

    def _poly_zenith(self, rho: np.ndarray) -> np.ndarray:
        # Newton on the increasing polynomial, started from a dense-table interpolation
        x_tab = np.linspace(0.0, 1.5, 3001)
        r_tab = np.polyval(self._poly(), x_tab)
        ok = np.r_[True, np.diff(r_tab) > 0]
        last = int(np.argmin(ok)) if not ok.all() else ok.size
        x_tab, r_tab = x_tab[:last], r_tab[:last]
        x = np.interp(rho, r_tab, x_tab)
        p, dp = self._poly(), np.polyder(self._poly())
        for _ in range(4):
            with np.errstate(invalid="ignore", divide="ignore"):
                x = x - (np.polyval(p, x) - rho) / np.polyval(dp, x)
        bad = ~((rho >= 0) & (rho <= r_tab[-1]))
        return np.where(bad, np.nan, x * self.max_zenith)


@dataclass(frozen=True)
class ImageCircle:
    """The image circle of a hemispherical photo, in camrange pixel coordinates.

    Pixel ``(x, y)`` is column, row (y down) with pixel centres on whole
    numbers (the convention of :mod:`camrange.camera`): the centre of a
    1000 x 1000 image is ``(499.5, 499.5)``. A pixel is inside when the
    distance of its centre from ``(x_px, y_px)`` is at most ``radius_px``.

    Parameters
    ----------
    x_px, y_px : float
        Centre (px).
    radius_px : float
        Radius (px), > 0; the zenith angle ``max_zenith_deg`` of the lens.

    Raises
    ------
    TypeError
        If a field is not a number (a str, a bool, an array), naming it.
    CamrangeError
        If a field is not finite or the radius is not > 0.

    Examples
    --------
    >>> ImageCircle.from_hemispher(1136, 852, 754, image_height=1704)  # hemispheR's raster coordinates
    ImageCircle(x_px=1135.5, y_px=851.5, radius_px=754.0)
    """

    x_px: float
    y_px: float
    radius_px: float

    def __post_init__(self) -> None:
        for name in ("x_px", "y_px", "radius_px"):
            value = plain_number(getattr(self, name))  # np.array(100.0) too, stored as a number
            object.__setattr__(self, name, value)
            if not is_real_number(value):
                raise TypeError(f"{name} must be a number of pixels, got {type(value).__name__} {value!r}")
        values = (self.x_px, self.y_px, self.radius_px)
        if not all(math.isfinite(v) for v in values):
            raise CamrangeError(f"circle must be finite numbers, got {values}")
        if self.radius_px <= 0:
            raise CamrangeError(f"circle radius must be > 0 px, got {self.radius_px}")
        object.__setattr__(self, "x_px", float(self.x_px))
        object.__setattr__(self, "y_px", float(self.y_px))
        object.__setattr__(self, "radius_px", float(self.radius_px))

    @classmethod
    def from_hemispher(cls, xc: float, yc: float, rc: float, image_height: int) -> ImageCircle:
        """Convert hemispheR's ``circ.mask`` (R raster: origin bottom-left, pixel centres at +0.5)."""
        return cls(xc - 0.5, image_height - yc - 0.5, rc)

    def check_in_image(self, width: int, height: int) -> None:
        """Raise :class:`CamrangeError` unless the centre lies on the ``width x height`` image.

        The circle itself may extend past the image (a full-frame fisheye);
        what lies outside the image counts as not seen.
        """
        if not (-0.5 <= self.x_px <= width - 0.5 and -0.5 <= self.y_px <= height - 0.5):
            raise CamrangeError(
                f"circle centre ({self.x_px:g}, {self.y_px:g}) px is outside the {width}x{height} image"
            )

    def as_tuple(self) -> tuple[float, float, float]:
        """``(x_px, y_px, radius_px)``."""
        return (self.x_px, self.y_px, self.radius_px)


def parse_lens(spec: str, max_zenith_deg: float = 90.0) -> Lens:
    """A :class:`Lens` from its CLI spelling.

    Parameters
    ----------
    spec : str
        ``equidistant``, ``equisolid``, ``stereographic``, ``orthographic``,
        ``poly:a1,a2,...`` or a name of :data:`NAMED_LENSES` (case-insensitive,
        e.g. ``FC-E8``).
    max_zenith_deg : float
        Zenith angle at the circle edge (deg).

    Raises
    ------
    CamrangeError
        For an unknown name or unparsable coefficients.
    TypeError
        If *spec* is not a str (None, a number).

    Examples
    --------
    >>> parse_lens("poly:1,0,0").name
    'poly:1,0,0'
    >>> parse_lens("FC-E8").coefficients
    (1.06, 0.00498, -0.0639)
    """
    if not isinstance(spec, str):
        known = ", ".join([p for p in LENS_PROJECTIONS if p != "poly"] + ["poly:a1,a2,...", *NAMED_LENSES])
        raise TypeError(f"lens spec must be a str (one of {known}), got {type(spec).__name__} {spec!r}")
    key = spec.strip().lower()
    if key in NAMED_LENSES:
        return Lens("poly", max_zenith_deg, NAMED_LENSES[key], name=key)
    if key.startswith("poly:"):
        try:
            coefficients = tuple(float(v) for v in key[5:].split(",") if v.strip())
        except ValueError:
            raise CamrangeError(
                f"lens {spec!r}: poly coefficients must be numbers, e.g. poly:1.06,0.00498,-0.0639"
            ) from None
        return Lens("poly", max_zenith_deg, coefficients)
    if key in LENS_PROJECTIONS and key != "poly":
        return Lens(key, max_zenith_deg)  # type: ignore[arg-type]
    known = [p for p in LENS_PROJECTIONS if p != "poly"] + ["poly:a1,a2,..."] + list(NAMED_LENSES)
    raise CamrangeError(f"unknown lens {spec!r}; known: {', '.join(known)}")
