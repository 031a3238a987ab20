"""``camrange range``: a camera's effective range for a tolerated error (paper section 4.2, generalised).

Prints the near limit (the blind area, or farther for steep cameras) and the
far limit of the ground-plane model, and the error a pixel shift of the point
of interest causes at a few distances, all on the ground straight ahead
(:func:`~camrange.distance.effective_range_m`). ``--json`` prints one document with the
keys ``near_m``, ``far_m``, ``blind_area_m``, ``horizon_row_px``,
``max_error_pct``, ``pixel_error_px`` and ``table`` (rows ``distance_m``,
``error_m``, ``error_pct``); ``near_m`` and ``far_m`` are ``null`` when there is
no effective range, ``horizon_row_px`` when no horizon is in view.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from camrange.camera import load_camera
from camrange.cli._output import echo_json
from camrange.cli.camera import warn_principal_point
from camrange.distance import effective_range_m, pixel_shift_error_m
from camrange.errors import CamrangeError

__all__ = ["range_", "range_report"]

#: Distances (m) of the error table, besides the near and far limits.
TABLE_DISTANCES_M = (2.5, 5.0, 10.0, 20.0, 40.0, 80.0)


def range_report(camera_path: Path, max_error_pct: float, pixel_error_px: float) -> dict[str, Any]:
    """The document ``camrange range --json`` prints.

    Parameters
    ----------
    camera_path : Path
        Camera file.
    max_error_pct : float
        Tolerated error (%).
    pixel_error_px : float
        Shift of the point of interest (px).

    Raises
    ------
    CamrangeError
        For an unreadable camera file or a non-positive tolerance.
    """
    for name, value in (("--max-error-pct", max_error_pct), ("--pixel-error-px", pixel_error_px)):
        if not (math.isfinite(value) and value > 0):
            raise CamrangeError(f"{name} must be a positive number, got {value:g}")
    camera = load_camera(camera_path)
    warn_principal_point(camera.model, str(camera_path))  # as camera show says it; the report goes on
    near, far = effective_range_m(camera, max_error_pct, pixel_error_px)
    blind = camera.blind_area_m()
    distances = sorted({*(d for d in (near, far) if math.isfinite(d)), *TABLE_DISTANCES_M})
    err = pixel_shift_error_m(camera, np.array(distances, dtype=np.float64), pixel_error_px)
    table = [  # NaN: not in view straight ahead (nearer than the blind area of a camera not rolled)
        {"distance_m": d, "error_m": float(e), "error_pct": float(100.0 * e / d)}
        for d, e in zip(distances, err, strict=True)
        if not math.isnan(e)
    ]
    return {
        "camera": str(camera_path),
        "max_error_pct": max_error_pct,
        "pixel_error_px": pixel_error_px,
        "near_m": near,
        "far_m": far,
        "blind_area_m": blind,
        "horizon_row_px": camera.horizon_row(),
        "table": table,
    }


def _fmt(value: float, unit: str = " m") -> str:
    return f"{value:.3f}{unit}" if math.isfinite(value) else "none"


def range_(
    camera: Annotated[
        Path,
        typer.Option(
            "--camera", help="Camera file (camrange JSON, or an OpenCV calibration: YAML, XML or JSON)."
        ),
    ],
    max_error_pct: Annotated[
        float, typer.Option("--max-error-pct", help="Tolerated error of the ground-plane distance (%).")
    ] = 5.0,
    pixel_error_px: Annotated[
        float, typer.Option("--pixel-error-px", help="Shift of the box's bottom edge (px).")
    ] = 1.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Effective range of a camera: where a pixel error stays within --max-error-pct."""
    doc = range_report(camera, max_error_pct, pixel_error_px)
    if json_out:
        echo_json(doc)
        return
    head = f"effective range for {max_error_pct:g} % error at {pixel_error_px:g} px: "
    if math.isfinite(doc["near_m"]) and math.isfinite(doc["far_m"]):
        typer.echo(f"{head}{_fmt(doc['near_m'])} (near) to {_fmt(doc['far_m'])} (far)")
    else:
        typer.echo(f"{head}none (near) to none (far): no ground straight ahead in view meets it")
    horizon = doc["horizon_row_px"]
    horizon_text = _fmt(horizon, " px") if math.isfinite(horizon) else "none (no horizon in view)"
    typer.echo(f"blind area: {_fmt(doc['blind_area_m'])}; horizon row: {horizon_text}")
    typer.echo(f"{'distance_m':>11} {'error_m':>9} {'error_pct':>9}")
    for row in doc["table"]:
        typer.echo(f"{row['distance_m']:11.3f} {row['error_m']:9.3f} {row['error_pct']:9.2f}")
