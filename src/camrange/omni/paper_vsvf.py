"""The 360-degree paper's formulas and tables, implemented as given and labelled.

Source: "Distance estimation technique from 360-degree images in built-in
environments" (shared/papers/vsvf-360-distance.txt; shared/docs/method.md
part B). Each function names the equation it implements. The paper is loose
(units are often unstated, some equations are not dimensionally sound); the
functions reproduce it faithfully and the docstrings say where it is loose.
camrange's own geometric method is :mod:`camrange.omni.layout`.

The zone statistics (:func:`zone_statistics`, :func:`check_table5`) recompute
Table 5 from the per-shot estimates of Table 2 and list where the paper's own
columns disagree with the recomputation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from camrange.camera.conversions import fov_from_sensor_deg
from camrange.errors import CamrangeError
from camrange.omni._files import read_csv_rows
from camrange.tables import read_number, shown_cell
from camrange.textfiles import underflows

__all__ = [
    "ED_BOUNDS",
    "PAPER_PX_TO_M",
    "EdRegression",
    "Table5Mismatch",
    "ZoneStatistics",
    "average_viewpoint_m",
    "check_table5",
    "distance_from_fov_svf_m",
    "distance_from_visual_angle_m",
    "ed_regression",
    "fit_ed_regression",
    "fov_factor",
    "fov_from_sensor_deg",
    "image_scale",
    "paper_image_processing_size",
    "paper_px_to_m",
    "read_table2",
    "read_table5",
    "svf_modified_distance_m",
    "visual_angle_deg",
    "zone_statistics",
    "zone_true_sizes",
]

Dimension = Literal["width", "height"]
DIMENSIONS: tuple[Dimension, ...] = ("width", "height")

#: The paper's pixel-to-metre constant of eq. 22-23, 0.000264583333 m/px: 1/96
#: inch, i.e. a screen at 96 DPI. It is a display convention, not a camera
#: property; camrange uses it only in :func:`paper_px_to_m`.
PAPER_PX_TO_M: float = 0.0254 / 96.0

#: The paper's regression bounds ED = B*TD + G*VA (section 3, after Table 4):
#: under-estimation (B = 0.860, G = 0.175) and over-estimation (B = 1.108, G = 0.164).
ED_BOUNDS: dict[str, tuple[float, float]] = {"under": (0.860, 0.175), "over": (1.108, 0.164)}


def _f(x: np.ndarray | float) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def average_viewpoint_m(height_m: np.ndarray | float, fov_deg: np.ndarray | float) -> np.ndarray:
    """Eq. 1: average viewpoint = height above ground / tan(FOV / 2).

    Parameters
    ----------
    height_m : float or array_like
        Camera height above the ground (m).
    fov_deg : float or array_like
        Field of view (deg); 180 deg gives 0 (tan -> inf).

    Returns
    -------
    numpy.ndarray
        Distance (m) at which the lower edge of the view meets the ground.

    Examples
    --------
    >>> round(float(average_viewpoint_m(1.6, 90.0)), 6)  # 1.6 / tan(45 deg)
    1.6
    """
    return _f(height_m) / np.tan(np.radians(_f(fov_deg)) / 2.0)


def image_scale(
    sensor_size: np.ndarray | float,
    distance: np.ndarray | float,
    focal_length: np.ndarray | float,
    object_size: np.ndarray | float,
) -> np.ndarray:
    """Eq. 2: image scale = sensor size * distance / (focal length * object size).

    Dimensionless when sensor size and focal length share a unit and distance
    and object size share another (the paper does not say which).

    Examples
    --------
    >>> float(image_scale(36.0, 10.0, 18.0, 2.0))  # (36 * 10) / (18 * 2)
    10.0
    """
    return _f(sensor_size) * _f(distance) / (_f(focal_length) * _f(object_size))


def visual_angle_deg(size_m: np.ndarray | float, distance_m: np.ndarray | float) -> np.ndarray:
    """Eq. 11 and 24: visual angle VA = 2 * atan(size / (2 * distance)), in degrees.

    In eq. 11 ``size`` is the diameter D of the fisheye image and ``distance``
    the camera-corridor distance L; eq. 24 is the same with an object's size
    and viewing distance.

    Examples
    --------
    >>> round(float(visual_angle_deg(2.0, 1.0)), 6)  # 2 * atan(1) = 90 deg
    90.0
    """
    return np.degrees(2.0 * np.arctan(_f(size_m) / (2.0 * _f(distance_m))))


def distance_from_visual_angle_m(
    size_m: np.ndarray | float, visual_angle_deg: np.ndarray | float
) -> np.ndarray:
    """Eq. 25: distance = object size / (2 * tan(VA / 2)), the inverse of eq. 24.

    Examples
    --------
    >>> round(float(distance_from_visual_angle_m(2.0, 90.0)), 6)
    1.0
    """
    return _f(size_m) / (2.0 * np.tan(np.radians(_f(visual_angle_deg)) / 2.0))


def svf_modified_distance_m(
    size_m: np.ndarray | float, visual_angle_deg: np.ndarray | float, svf: np.ndarray | float
) -> np.ndarray:
    """Eq. 27: the SVF-modified distance = eq. 25 / SVF.

    ``svf`` is a fraction in (0, 1] (eq. 26 multiplies it by 100 %; dividing by
    a percentage would scale the distance by 1/100). SVF = 0 gives ``inf``.

    Examples
    --------
    >>> round(float(svf_modified_distance_m(2.0, 90.0, 0.5)), 6)
    2.0
    """
    with np.errstate(divide="ignore"):
        return distance_from_visual_angle_m(size_m, visual_angle_deg) / _f(svf)


def distance_from_fov_svf_m(
    object_height_m: np.ndarray | float,
    sensor_size: np.ndarray | float,
    fov_deg: np.ndarray | float,
    pixel_height: np.ndarray | float,
    svf: np.ndarray | float,
) -> np.ndarray:
    """Eq. 4: distance = object height * sensor size / (2 tan(FOV/2) * pixel height * SVF).

    The paper gives no units; with ``sensor_size`` and ``pixel_height`` in the
    same unit (e.g. both px) the result has the unit of ``object_height_m``.

    Examples
    --------
    >>> round(float(distance_from_fov_svf_m(1.7, 1000.0, 90.0, 100.0, 1.0)), 6)  # 1.7 * 1000 / (2 * 100)
    8.5
    """
    with np.errstate(divide="ignore"):
        return (
            _f(object_height_m)
            * _f(sensor_size)
            / (2.0 * np.tan(np.radians(_f(fov_deg)) / 2.0) * _f(pixel_height) * _f(svf))
        )


def fov_factor(
    height_m: np.ndarray | float, width_m: np.ndarray | float, horizon_limit: np.ndarray | float
) -> np.ndarray:
    """Eq. 28: FOV factor = cbrt((2e - pi) * |atan(H/3 + W/3 - H*W/2)| * HL).

    The paper states it for a mean height / width ratio below 3; elsewhere the
    result is NaN. H and W are the mean height and width, HL the "limit of the
    horizon" (the paper does not define its unit).

    Examples
    --------
    >>> round(float(fov_factor(2.0, 2.0, 1.0)), 6)  # cbrt((2e - pi) * atan(2/3 + 2/3 - 2))
    1.105059
    """
    h, w, hl = np.broadcast_arrays(_f(height_m), _f(width_m), _f(horizon_limit))
    inner = np.abs(np.arctan(h / 3.0 + w / 3.0 - h * w / 2.0))
    out = np.cbrt((2.0 * math.e - math.pi) * inner * hl)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(h / w < 3.0, out, np.nan)


def paper_px_to_m(pixels: np.ndarray | float) -> np.ndarray:
    """The paper's screen-DPI step of eq. 22-23: metres = px * 0.000264583333.

    The constant is 1/96 inch (:data:`PAPER_PX_TO_M`), the size of a pixel on a
    96-DPI screen, not anything the camera knows; it is implemented only to
    reproduce the paper.

    Examples
    --------
    >>> round(float(paper_px_to_m(96.0)), 6)  # 96 px = 1 inch
    0.0254
    """
    return _f(pixels) * PAPER_PX_TO_M


def paper_image_processing_size(
    orientation: np.ndarray | float,
    true_size: np.ndarray | float,
    aspect_ratio: np.ndarray | float,
    centroid_x: np.ndarray | float,
) -> np.ndarray:
    """Eq. 22-23: [IP]_W = Orien * W + AR * Cent (and [IP]_H with H), as printed.

    ``true_size`` is the actual width W (eq. 22) or height H (eq. 23); the
    paper converts the pixel-valued result to metres with
    :func:`paper_px_to_m`. The formula mixes an angle, a length, a ratio and a
    pixel coordinate; it is reproduced, not endorsed.

    Examples
    --------
    >>> float(paper_image_processing_size(2.0, 3.0, 0.5, 10.0))  # 2*3 + 0.5*10
    11.0
    """
    return _f(orientation) * _f(true_size) + _f(aspect_ratio) * _f(centroid_x)


# --------------------------------------------------------------------------- regression


@dataclass(frozen=True)
class EdRegression:
    """A least-squares fit of the paper's ED = B*TD + G*VA (no intercept).

    Parameters
    ----------
    b : float
        Coefficient on the true distance TD.
    g : float
        Coefficient on the visual angle VA (per degree).
    r_squared : float
        ``1 - SS_res / SS_tot`` with ``SS_tot`` about the mean of ED (the
        ordinary, centred R^2; the paper reports 0.90 without saying which).
    n : int
        Number of observations.
    """

    b: float
    g: float
    r_squared: float
    n: int


def ed_regression(
    true_distance_m: np.ndarray | float,
    visual_angle_deg: np.ndarray | float,
    b: float,
    g: float,
) -> np.ndarray:
    """The paper's perceived-distance model ED = B*TD + G*VA (eq. 12 and the text after Table 4).

    The paper does not state the unit of VA; camrange uses degrees, so ``g``
    is per degree. :data:`ED_BOUNDS` holds the paper's under/over-estimation
    coefficients.

    Examples
    --------
    >>> b, g = ED_BOUNDS["under"]
    >>> round(float(ed_regression(10.0, 2.0, b, g)), 3)  # 0.860 * 10 + 0.175 * 2
    8.95
    """
    return b * _f(true_distance_m) + g * _f(visual_angle_deg)


def fit_ed_regression(
    true_distance_m: np.ndarray,
    visual_angle_deg: np.ndarray,
    estimated_distance_m: np.ndarray,
) -> EdRegression:
    """Fit ED = B*TD + G*VA by least squares (no intercept, as the paper writes it).

    Parameters
    ----------
    true_distance_m, visual_angle_deg, estimated_distance_m : array_like, shape (N,)
        Observations; rows with a NaN are dropped.

    Returns
    -------
    EdRegression

    Raises
    ------
    ValueError
        With fewer than two usable rows or mismatched lengths.

    Examples
    --------
    >>> td = np.array([1.0, 2.0, 3.0, 4.0]); va = np.array([10.0, 5.0, 3.0, 1.0])
    >>> fit = fit_ed_regression(td, va, 0.9 * td + 0.2 * va)
    >>> round(fit.b, 6), round(fit.g, 6), round(fit.r_squared, 6)
    (0.9, 0.2, 1.0)
    """
    td, va, ed = (
        np.asarray(a, dtype=np.float64).ravel()
        for a in (true_distance_m, visual_angle_deg, estimated_distance_m)
    )
    if not (td.shape == va.shape == ed.shape):
        raise ValueError(f"lengths differ: TD {td.shape}, VA {va.shape}, ED {ed.shape}")
    ok = np.isfinite(td) & np.isfinite(va) & np.isfinite(ed)
    td, va, ed = td[ok], va[ok], ed[ok]
    if td.size < 2:
        raise ValueError(f"need at least two finite observations, got {td.size}")
    design = np.stack([td, va], axis=1)
    (b, g), *_ = np.linalg.lstsq(design, ed, rcond=None)
    residual = ed - design @ np.array([b, g])
    ss_tot = float(np.sum((ed - ed.mean()) ** 2))
    r2 = 1.0 - float(np.sum(residual**2)) / ss_tot if ss_tot > 0 else float("nan")
    return EdRegression(float(b), float(g), r2, int(td.size))


# --------------------------------------------------------------------------- tables 2 and 5


def _read_csv(path: Path, required: Sequence[str]) -> list[tuple[int, dict[str, str]]]:
    """The data rows of a CSV file with a header, each with its line number in the file.

    Lines are numbered as :func:`camrange.tables.read_columns` numbers them
    (:func:`camrange.omni._files.read_csv_rows`): 1-based over the whole file,
    blank lines (spaces only, too) skipped but counted, so ``path:7`` is line 7
    in an editor; the header is the first non-blank line. Rows are read as
    ``read_columns`` reads them: one per line, with as many cells as the header.
    """
    _, rows = read_csv_rows(path, required=required, strict=True)
    if not rows:
        raise CamrangeError(f"{path}: no data rows")
    return rows


def _num(path: Path, row: Mapping[str, str], key: str, line: int) -> float:
    """The finite number in column *key* of *row* (line *line* of *path*), or one line naming the cell."""
    cell = row[key]
    if not cell.strip():
        raise CamrangeError(f"{path}:{line}: column {key!r} is empty")
    value = read_number(cell)  # float() reads "1_0" as 10, "٠.74" as 0.74, and no "1.#INF"
    if value is None:
        raise CamrangeError(f"{path}:{line}: column {key!r} is not a number: {shown_cell(cell)}")
    if not math.isfinite(value):
        raise CamrangeError(f"{path}:{line}: column {key!r} must be a finite number, got {shown_cell(cell)}")
    if value == 0 and underflows(cell):  # 1e-400 was 0.0 in silence
        raise CamrangeError(
            f"{path}:{line}: column {key!r} is too small to be told from 0, got {shown_cell(cell)}"
        )
    return value


def _whole(path: Path, row: Mapping[str, str], key: str, line: int) -> int:
    """:func:`_num` of a zone or shot number, which must be a whole number (``1.5`` is no zone)."""
    value = _num(path, row, key, line)
    if not value.is_integer():
        shown = shown_cell(row[key])
        raise CamrangeError(f"{path}:{line}: column {key!r} must be a whole number, got {shown}")
    return int(value)


def _once(path: Path, seen: dict[Any, int], key: Any, what: str, line: int) -> None:
    """Refuse *key* (a zone, a zone's shot) met again on line *line*: which of the rows is meant."""
    if key in seen:
        raise CamrangeError(f"{path}:{line}: {what} is given more than once (lines {seen[key]} and {line})")
    seen[key] = line


def _length(path: Path, row: Mapping[str, str], key: str, line: int) -> float:
    """:func:`_num` of a size in metres, which must also be positive."""
    value = _num(path, row, key, line)
    if not value > 0:
        raise CamrangeError(
            f"{path}:{line}: column {key!r}: a size must be a positive number of metres, got {value:g}"
        )
    return value


def read_table2(path: str | Path) -> dict[int, dict[str, np.ndarray]]:
    """Per-shot estimates of Table 2 (``zone, shot, estimated_width_m, estimated_height_m``).

    Returns
    -------
    dict
        ``{zone: {"width": (n,), "height": (n,)}}`` in metres, shots in file order.

    Raises
    ------
    CamrangeError
        Unreadable or non-UTF-8 file, a missing column, a row over several
        lines (an unclosed quote) or of another number of cells than the
        header, a cell that is empty or not a finite number, a zone or shot
        that is not a whole number, a zone's shot given twice (both lines
        named), or a size (width, height, mean) that is not positive (named
        ``path:line`` and column).
    """
    path = Path(path)
    cols = ["zone", "shot", "estimated_width_m", "estimated_height_m"]
    out: dict[int, dict[str, list[float]]] = {}
    seen: dict[Any, int] = {}
    for i, row in _read_csv(path, cols):
        zone = _whole(path, row, "zone", i)
        shot = _whole(path, row, "shot", i)
        _once(path, seen, (zone, shot), f"zone {zone} shot {shot}", i)
        z = out.setdefault(zone, {"width": [], "height": []})
        z["width"].append(_length(path, row, "estimated_width_m", i))
        z["height"].append(_length(path, row, "estimated_height_m", i))
    return {k: {d: np.array(v[d]) for d in DIMENSIONS} for k, v in sorted(out.items())}


#: Table 5's columns per dimension, as named in shared/data/paper/vsvf_table4_5_zones.csv.
TABLE5_COLUMNS: tuple[str, ...] = ("mean_m", "variance", "sd", "standard_error")


#: Table 4/5 columns that are sizes in metres (positive): the true sizes and the means.
_TABLE5_SIZES = frozenset({"true_width_m", "true_height_m", "width_mean_m", "height_mean_m"})


def read_table5(path: str | Path) -> dict[int, dict[str, float]]:
    """Tables 4 and 5 per zone (true sizes, VSVF, FOV ratio, PV and the statistics columns).

    Returns
    -------
    dict
        ``{zone: {column: value}}`` with the file's column names.

    Raises
    ------
    CamrangeError
        As :func:`read_table2`; a zone given twice is refused with both lines.
    """
    path = Path(path)
    required = ["zone", "true_width_m", "true_height_m"] + [
        f"{d}_{c}" for d in DIMENSIONS for c in TABLE5_COLUMNS
    ]
    rows = _read_csv(path, required)
    out: dict[int, dict[str, float]] = {}
    seen: dict[Any, int] = {}
    for i, row in rows:
        zone = _whole(path, row, "zone", i)
        _once(path, seen, zone, f"zone {zone}", i)
        out[zone] = {
            k: (_length if k in _TABLE5_SIZES else _num)(path, row, k, i) for k in row if k != "zone"
        }
    return out


@dataclass(frozen=True)
class ZoneStatistics:
    """Statistics of one zone and dimension, recomputed from Table 2.

    Parameters
    ----------
    zone : int
    dimension : {"width", "height"}
    n : int
        Number of shots.
    true_m : float
        True size (Table 4/5).
    mean_m : float
        Mean of the shots' estimates.
    sd_sample_m, sd_population_m : float
        Standard deviation with n - 1 and with n in the denominator.
    variance_sample_m2 : float
        ``sd_sample_m ** 2``.
    standard_error_paper_m : float
        Table 5's "standard error" as the paper computes it: ``(true - mean) / 2``.
    standard_error_of_mean_m : float
        The usual standard error of the mean, ``sd_sample / sqrt(n)``.
    half_mean_square_error_m2 : float
        ``mean((x - true)^2) / 2``: what Table 5's "variance" column turns out
        to hold (it matches to 4 digits wherever the zone's mean matches).
    relative_error_pct : float
        ``(mean - true) / true * 100``: how far the paper's method is off.
    """

    zone: int
    dimension: str
    n: int
    true_m: float
    mean_m: float
    sd_sample_m: float
    sd_population_m: float
    variance_sample_m2: float
    standard_error_paper_m: float
    standard_error_of_mean_m: float
    half_mean_square_error_m2: float
    relative_error_pct: float


def zone_statistics(
    table2: Mapping[int, Mapping[str, np.ndarray]], true_sizes_m: Mapping[int, Mapping[str, float]]
) -> list[ZoneStatistics]:
    """Recompute Table 5's statistics from the per-shot estimates of Table 2.

    Parameters
    ----------
    table2 : mapping
        ``{zone: {"width": (n,), "height": (n,)}}`` (:func:`read_table2`).
    true_sizes_m : mapping
        ``{zone: {"width": w, "height": h}}`` true sizes (m).

    Returns
    -------
    list of ZoneStatistics
        Zone by zone, width then height.

    Examples
    --------
    >>> s = zone_statistics({1: {"width": np.array([0.7, 0.8]), "height": np.array([3.0, 3.2])}},
    ...                     {1: {"width": 0.85, "height": 3.8}})
    >>> round(s[0].mean_m, 6), round(s[0].standard_error_paper_m, 6)  # (0.85 - 0.75) / 2
    (0.75, 0.05)
    """
    out = []
    for zone in sorted(table2):
        for dim in DIMENSIONS:
            x = np.asarray(table2[zone][dim], dtype=np.float64)
            true = float(true_sizes_m[zone][dim])
            n = int(x.size)
            mean = float(x.mean())
            sd_s = float(x.std(ddof=1)) if n > 1 else float("nan")
            out.append(
                ZoneStatistics(
                    zone=zone,
                    dimension=dim,
                    n=n,
                    true_m=true,
                    mean_m=mean,
                    sd_sample_m=sd_s,
                    sd_population_m=float(x.std(ddof=0)),
                    variance_sample_m2=sd_s**2,
                    standard_error_paper_m=(true - mean) / 2.0,
                    standard_error_of_mean_m=sd_s / math.sqrt(n),
                    half_mean_square_error_m2=float(np.mean((x - true) ** 2)) / 2.0,
                    relative_error_pct=(mean - true) / true * 100.0,
                )
            )
    return out


@dataclass(frozen=True)
class Table5Mismatch:
    """One cell of Table 5 that its own definition or Table 2 does not reproduce.

    Parameters
    ----------
    zone : int
    dimension : {"width", "height"}
    column : str
        Table 5 column (``mean_m``, ``sd``, ``variance``, ``standard_error``).
    paper : float
        The printed value.
    recomputed : float
        The value recomputed from Table 2 by the column's definition.
    relative_difference : float
        ``(paper - recomputed) / |recomputed|``.
    note : str
        What was compared.
    """

    zone: int
    dimension: str
    column: str
    paper: float
    recomputed: float
    relative_difference: float
    note: str


def check_table5(
    statistics: Sequence[ZoneStatistics],
    table5: Mapping[int, Mapping[str, float]],
    *,
    rtol: float = 5e-4,
) -> list[Table5Mismatch]:
    """Compare every Table 5 cell with its recomputation and list the mismatches.

    Checks, per zone and dimension:

    * ``mean_m`` against the mean of the Table 2 shots;
    * ``sd`` against the sample SD (n - 1) of the shots (also notes when the
      population SD would match instead);
    * ``variance`` against the paper's own ``sd ** 2`` (internal consistency),
      and against ``mean((x - true)^2) / 2`` of the shots, which is what the
      column holds;
    * ``standard_error`` against ``(true - paper mean) / 2``, the definition
      the paper uses (method.md), and notes it is not ``sd / sqrt(n)``.

    Parameters
    ----------
    statistics : sequence of ZoneStatistics
        From :func:`zone_statistics`.
    table5 : mapping
        From :func:`read_table5`.
    rtol : float
        Relative tolerance; the paper prints 6-9 significant digits, so
        5e-4 separates rounding from a real disagreement.

    Returns
    -------
    list of Table5Mismatch
        Empty when the table is consistent.
    """
    out: list[Table5Mismatch] = []

    def compare(s: ZoneStatistics, column: str, paper: float, recomputed: float, note: str) -> None:
        rel = (paper - recomputed) / abs(recomputed) if recomputed != 0 else math.inf
        if not abs(rel) <= rtol:
            out.append(Table5Mismatch(s.zone, s.dimension, column, paper, recomputed, rel, note))

    for s in statistics:
        row = table5[s.zone]
        d = s.dimension
        compare(s, "mean_m", row[f"{d}_mean_m"], s.mean_m, f"mean of the {s.n} Table 2 shots")
        paper_sd = row[f"{d}_sd"]
        pop = abs(paper_sd - s.sd_population_m) <= rtol * s.sd_population_m
        compare(
            s,
            "sd",
            paper_sd,
            s.sd_sample_m,
            "sample SD (n-1) of the Table 2 shots" + ("; matches the population SD" if pop else ""),
        )
        compare(s, "variance", row[f"{d}_variance"], paper_sd**2, "the paper's own SD squared")
        compare(
            s,
            "variance",
            row[f"{d}_variance"],
            s.half_mean_square_error_m2,
            "mean((x - true)^2) / 2 of the Table 2 shots",
        )
        se_def = (row[f"true_{d}_m"] - row[f"{d}_mean_m"]) / 2.0
        compare(
            s,
            "standard_error",
            row[f"{d}_standard_error"],
            se_def,
            "(true - paper mean) / 2, the paper's definition",
        )
    return out


def zone_true_sizes(table5: Mapping[int, Mapping[str, float]]) -> dict[int, dict[str, float]]:
    """``{zone: {"width": true_width_m, "height": true_height_m}}`` from :func:`read_table5`."""
    return {z: {d: row[f"true_{d}_m"] for d in DIMENSIONS} for z, row in table5.items()}
