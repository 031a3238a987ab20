"""Read room-boundary annotations: LayoutMP3D / PanoAnnotator JSON, and CSV pixel points.

**LayoutMP3D and PanoAnnotator JSON** (the same format; LGT-Net's example
and demo files in shared/data/pano): ``cameraHeight`` (m),
``layoutHeight`` (floor to ceiling, m), optionally ``cameraCeilingHeight``
(= layoutHeight - cameraHeight), ``layoutPoints.points[i].xyz`` the room
corners in metres and ``coords`` their panorama position as fractions of the
width and height, ``layoutWalls.walls[j].pointsIdx`` the corner pairs of each
wall. The corner frame is y up, with ``u = 0.5 + atan2(x, -z) / 2pi`` and
``v = 0.5 - atan2(y, hypot(x, z)) / pi`` (checked against the stored
``coords``), i.e. camrange camera coordinates ``(x, -y, -z)``. The stored xyz
lie on the horizontal plane through the camera; the floor corner is
``(x, -cameraHeight, z)`` and the ceiling corner ``(x, cameraCeilingHeight, z)``,
as the format defines them (LGT-Net reads it the same way).

**CSV**: a header with ``u,v,kind`` (pixels, pixel centres at integers;
``kind`` is ``floor`` or ``ceiling``); other columns are ignored. Blank lines
are skipped (the header is the first non-blank line) and errors name the
line as an editor numbers it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from camrange.camera import Equirectangular
from camrange.errors import CamrangeError
from camrange.omni._files import read_csv_rows, read_text
from camrange.omni.layout import Boundaries
from camrange.tables import read_number
from camrange.textfiles import loads_json, shown_cell, underflows

__all__ = ["AnnotatedLayout", "read_boundaries", "read_boundary_csv", "read_layout_json"]


class AnnotatedLayout:
    """A parsed LayoutMP3D / PanoAnnotator annotation.

    Attributes
    ----------
    boundaries : Boundaries
        Floor and ceiling corner pixels, in wall order (``corners=True``).
    camera_height_m, camera_ceiling_m, layout_height_m : float
        The annotation's heights (m).
    corners_m : numpy.ndarray, shape (N, 2)
        Corners in camrange's ground frame (x right, y forward), m.
    wall_distances_m : numpy.ndarray, shape (M,)
        ``|d|`` of each wall's ``planeEquation`` (m), if given.
    coords_error_px : float
        Largest difference between the stored ``coords`` and the projection of
        ``xyz`` (px): small when the sign convention is right.
    """

    def __init__(
        self,
        boundaries: Boundaries,
        camera_height_m: float,
        camera_ceiling_m: float,
        corners_m: np.ndarray,
        wall_distances_m: np.ndarray,
        coords_error_px: float,
    ) -> None:
        self.boundaries = boundaries
        self.camera_height_m = camera_height_m
        self.camera_ceiling_m = camera_ceiling_m
        self.layout_height_m = camera_height_m + camera_ceiling_m
        self.corners_m = corners_m
        self.wall_distances_m = wall_distances_m
        self.coords_error_px = coords_error_px


def _num(doc: dict[str, Any], key: str, path: Path) -> float:
    try:
        value = float(doc[key])
    except KeyError as exc:
        raise CamrangeError(f"{path}: no {key!r} in the layout annotation") from exc
    except (TypeError, ValueError) as exc:
        raise CamrangeError(f"{path}: {key!r} is not a number") from exc
    if not math.isfinite(value) or value <= 0:
        raise CamrangeError(f"{path}: {key!r} must be a positive number of metres, got {value}")
    return value


def _check_corners(path: Path, xyz: np.ndarray) -> None:
    """Raise :class:`CamrangeError` naming *path* unless the corners ``(N, 3)`` can make a room.

    Each corner must be finite and off the camera's vertical axis (a corner
    straight below the camera has no direction), and the corners, in wall
    order, must enclose an area (not all on one line, nor all one point).
    """
    bad = [i for i in range(xyz.shape[0]) if not np.isfinite(xyz[i]).all()]
    if bad:
        raise CamrangeError(f"{path}: corner xyz must be finite numbers, got {xyz[bad[0]].tolist()}")
    ground = xyz[:, [0, 2]]
    distance = np.hypot(ground[:, 0], ground[:, 1])
    scale = float(distance.max())
    at_camera = np.flatnonzero(distance <= 1e-6 * max(scale, 1.0))
    if at_camera.size:
        raise CamrangeError(
            f"{path}: {at_camera.size} of the {xyz.shape[0]} room corners have xyz x = z = 0, the "
            "camera's own position: a corner must lie to one side of the camera"
        )
    x, z = ground[:, 0], ground[:, 1]
    area = 0.5 * abs(float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1))))
    if area <= 1e-6 * scale**2:
        raise CamrangeError(
            f"{path}: the {xyz.shape[0]} corners enclose no floor area (all on one line): not a room outline"
        )


def read_layout_json(path: str | Path, width: int = 1024, height: int = 512) -> AnnotatedLayout:
    """Read a LayoutMP3D / PanoAnnotator layout JSON.

    Parameters
    ----------
    path : str or Path
    width, height : int
        Size of the panorama the pixels are wanted for (px, 2:1).

    Returns
    -------
    AnnotatedLayout

    Raises
    ------
    CamrangeError
        Unreadable or non-UTF-8 file, missing keys, an integer beyond a
        float's range (its field named), fewer than three corners, or
        degenerate corners (not finite, at the camera's position, or
        enclosing no area), naming the file.
    """
    path = Path(path)
    try:
        doc = loads_json(read_text(path), str(path))  # a number of 5000 digits is named by its field
    except json.JSONDecodeError as exc:
        raise CamrangeError(f"{path}: not JSON ({exc.msg}, line {exc.lineno})") from exc
    except RecursionError:  # nesting deeper than Python's parser goes
        raise CamrangeError(f"{path}: JSON nested too deeply to be a layout annotation") from None
    if not isinstance(doc, dict):
        raise CamrangeError(f"{path}: not a layout annotation (expected a JSON object)")
    cam_h = _num(doc, "cameraHeight", path)
    if "cameraCeilingHeight" in doc:
        cam_c = _num(doc, "cameraCeilingHeight", path)
    else:
        cam_c = _num(doc, "layoutHeight", path) - cam_h
        if cam_c <= 0:
            raise CamrangeError(f"{path}: layoutHeight must exceed cameraHeight")
    try:
        points = doc["layoutPoints"]["points"]
        xyz = np.array([p["xyz"] for p in points], dtype=np.float64).reshape(-1, 3)
        coords = np.array([p.get("coords", [np.nan, np.nan]) for p in points], dtype=np.float64)
        coords = coords.reshape(-1, 2)
        walls = doc.get("layoutWalls", {}).get("walls", [])
        pairs = [(int(w["pointsIdx"][0]), int(w["pointsIdx"][1])) for w in walls]
        order = [a for a, _ in pairs] if walls else list(range(len(points)))
        planes = np.array([abs(float(w["planeEquation"][3])) for w in walls if "planeEquation" in w])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise CamrangeError(f"{path}: malformed layoutPoints/layoutWalls ({exc})") from exc
    indices = order + [b for _, b in pairs]
    if len(order) < 3 or any(not 0 <= i < xyz.shape[0] for i in indices):
        raise CamrangeError(f"{path}: need at least three room corners with valid pointsIdx")
    pano = Equirectangular(width, height)
    xyz = xyz[order]
    coords = coords[order]
    _check_corners(path, xyz)
    # annotation frame (x right, y up, -z forward) -> camrange camera frame (x right, y down, z forward)
    cam = np.stack([xyz[:, 0], -xyz[:, 1], -xyz[:, 2]], axis=1)
    uv_stored = pano.project(cam)
    stored = np.stack([coords[:, 0] * width - 0.5, coords[:, 1] * height - 0.5], axis=1)
    du = np.abs((uv_stored[:, 0] - stored[:, 0] + width / 2) % width - width / 2)
    off = np.hypot(du, uv_stored[:, 1] - stored[:, 1])
    err = float(off[np.isfinite(off)].max()) if np.isfinite(off).any() else math.nan  # coords are optional
    floor = np.stack([xyz[:, 0], np.full(len(order), cam_h), -xyz[:, 2]], axis=1)
    ceiling = np.stack([xyz[:, 0], np.full(len(order), -cam_c), -xyz[:, 2]], axis=1)
    b = Boundaries(pano.project(floor), pano.project(ceiling), width, height, source="corners", corners=True)
    return AnnotatedLayout(b, cam_h, cam_c, np.stack([xyz[:, 0], -xyz[:, 2]], axis=1), planes, err)


def read_boundary_csv(path: str | Path, width: int, height: int) -> Boundaries:
    """Read boundary pixels from a CSV with columns ``u,v,kind`` (kind: floor | ceiling).

    Raises
    ------
    CamrangeError
        Unreadable or non-UTF-8 file, missing columns, a bad number or kind
        (naming the line as an editor numbers it: blank lines, spaces only
        too, are skipped but counted, and the header is the first non-blank
        line), a pixel too small to be told from 0 (``u '1e-400' is too small
        to be told from 0``, as label files say it), or floor points none of
        which is below the horizon.
    """
    path = Path(path)
    header, rows = read_csv_rows(path, strict=True)  # lines as an editor numbers them; a row per line
    if not rows or not {"u", "v", "kind"} <= set(header):
        raise CamrangeError(f"{path}: need a header with columns u,v,kind and at least one row")
    pts: dict[str, list[tuple[float, float]]] = {"floor": [], "ceiling": []}
    for line, row in rows:
        kind = (row["kind"] or "").strip().lower()
        if kind not in pts:
            raise CamrangeError(f"{path}:{line}: kind must be floor or ceiling, got {row['kind']!r}")
        u_text, v_text = row["u"], row["v"]
        if not (isinstance(u_text, str) and isinstance(v_text, str)):  # a short row
            raise CamrangeError(f"{path}:{line}: u and v must be numbers")
        u, v = read_number(u_text), read_number(v_text)  # float() reads "1_0" as 10, and no "1.#INF"
        if u is None or v is None:
            raise CamrangeError(f"{path}:{line}: u and v must be numbers")
        for name, value, text in (("u", u, u_text), ("v", v, v_text)):
            if value == 0 and underflows(text):  # 1e-400 was 0.0 in silence, as in tables and label files
                said = shown_cell(text.strip())
                raise CamrangeError(f"{path}:{line}: {name} {said} is too small to be told from 0")
            if not math.isfinite(value):  # as written, as tables say it (1e999 was said as the pixel inf)
                said = shown_cell(text.strip())
                raise CamrangeError(f"{path}:{line}: {name} {said} is not a finite number")
        if not (math.isfinite(u) and math.isfinite(v) and -0.5 <= v <= height - 0.5):
            raise CamrangeError(f"{path}:{line}: pixel ({u}, {v}) is outside the {width}x{height} panorama")
        pts[kind].append((u, v))
    horizon = (height - 1) / 2.0
    if pts["floor"] and all(v <= horizon for _, v in pts["floor"]):
        raise CamrangeError(
            f"{path}: none of the {len(pts['floor'])} floor points is below the horizon (v > {horizon:g} px "
            f"in the {width}x{height} panorama): floor-wall boundaries lie in its lower half"
        )
    return Boundaries(
        np.array(pts["floor"]).reshape(-1, 2),
        np.array(pts["ceiling"]).reshape(-1, 2),
        width,
        height,
        source="csv",
    )


def read_boundaries(path: str | Path, width: int, height: int) -> Boundaries:
    """Boundaries from a ``.json`` layout annotation or a ``.csv`` of pixel points."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        return read_layout_json(path, width, height).boundaries
    if path.suffix.lower() == ".csv":
        return read_boundary_csv(path, width, height)
    raise CamrangeError(
        f"{path}: corner/boundary files must be .json (LayoutMP3D/PanoAnnotator) or .csv (u,v,kind)"
    )
