"""Inputs of the room layout: :class:`Boundaries` copies and checks its points, heights are bounded.

Reference: a level camera 1.5 m up, 0.5 m from the left wall of a 2 m wide
corridor (the doctest of :func:`estimate_layout`): a floor pixel at longitude
``atan2(x, y)`` and depression ``atan2(1.5, hypot(x, y))`` is the floor point
``(x, y)``, so the width is 2 m at any camera height given as 1.5 m.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from camrange.camera import Equirectangular
from camrange.camera.pose import MAX_HEIGHT_M
from camrange.errors import CamrangeError
from camrange.omni.layout import Boundaries, estimate_layout

PANO = Equirectangular(720, 360)


def corridor_uv() -> np.ndarray:
    y = np.linspace(-6, 6, 200)
    pts = np.concatenate([np.stack([np.full_like(y, -0.5), y], 1), np.stack([np.full_like(y, 1.5), y], 1)])
    lon, lat = np.arctan2(pts[:, 0], pts[:, 1]), -np.arctan2(1.5, np.hypot(*pts.T))
    return PANO.pixels_of_lonlat(np.stack([lon, lat], 1))


# --------------------------------------------------------------------------- Boundaries


def test_boundaries_copy_the_callers_points_read_only():
    uv = corridor_uv()
    ceiling = np.array([[10.0, 100.0]])
    b = Boundaries(uv, ceiling, 720, 360)
    kept = uv.copy()
    uv[:] = 0.0  # the caller reuses its buffer
    ceiling[:] = 0.0
    assert np.array_equal(b.floor_uv, kept)
    assert b.ceiling_uv.tolist() == [[10.0, 100.0]]
    assert not b.floor_uv.flags.writeable and not b.ceiling_uv.flags.writeable
    assert estimate_layout(b, 1.5).width_m == pytest.approx(2.0, abs=1e-6)


@pytest.mark.parametrize(
    ("floor", "ceiling", "match"),
    [
        (np.ones((4, 3)), np.zeros((0, 2)), r"floor_uv: expected shape \(\.\.\., N, 2\), got \(4, 3\)"),
        (np.ones(5), np.zeros((0, 2)), r"floor_uv: expected shape \(N, 2\), got \(5,\)"),
        (np.ones(6), np.zeros((0, 2)), r"floor_uv: expected shape \(N, 2\), got \(6,\)"),
        (np.ones((2, 3, 2)), np.zeros((0, 2)), r"floor_uv: expected shape \(N, 2\), got \(2, 3, 2\)"),
        (np.ones((3, 2)), np.ones((1, 4)), r"ceiling_uv: expected shape \(\.\.\., N, 2\), got \(1, 4\)"),
    ],
)
def test_boundaries_refuse_points_not_n_by_2(floor, ceiling, match):
    with pytest.raises(ValueError, match=match):
        Boundaries(floor, ceiling, 720, 360)


@pytest.mark.parametrize("empty", [[], np.zeros(0), np.zeros((0, 2)), np.zeros((2, 0))])
def test_empty_ceiling_of_any_shape_is_no_points(empty):
    assert Boundaries(corridor_uv(), empty, 720, 360).ceiling_uv.shape == (0, 2)


# --------------------------------------------------------------------------- heights


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"camera_height_m": 1e300}, "at most 10000, got 1e\\+300"),
        ({"camera_height_m": MAX_HEIGHT_M * 1.001}, "at most 10000"),
        ({"room_height_m": 1e300}, "room_height_m must be a positive number of metres, at most 10000"),
        ({"camera_height_m": True}, "camera_height_m must be a number of metres, got True"),
        ({"camera_height_m": "1.5"}, "camera_height_m must be a number of metres, got '1.5'"),
        ({"camera_height_m": np.bool_(True)}, "must be a number of metres"),
        ({"camera_height_m": 0.0}, "positive"),
        ({"camera_height_m": -1.0}, "positive"),
        ({"camera_height_m": math.nan}, "positive"),
    ],
)
def test_heights_are_those_a_pose_holds(kwargs, match):
    with pytest.raises(CamrangeError, match=match):
        estimate_layout(Boundaries(corridor_uv(), np.zeros((0, 2)), 720, 360), **kwargs)


@pytest.mark.parametrize("h", [MAX_HEIGHT_M, np.float32(1.5), np.int64(2), 1e-3])
def test_heights_up_to_the_cap_scale_the_room(h):
    lay = estimate_layout(Boundaries(corridor_uv(), np.zeros((0, 2)), 720, 360), h)
    assert lay.camera_height_m == float(h)
    assert lay.width_m == pytest.approx(2.0 / 1.5 * float(h), rel=1e-6)  # 2 m at 1.5 m, scaled


# --------------------------------------------------------------------------- to_dict


def test_layout_to_dict_is_strict_json_and_what_the_cli_writes():
    from camrange.cli._output import to_jsonable

    lay = estimate_layout(Boundaries(corridor_uv(), np.zeros((0, 2)), 720, 360), 1.5)  # no ceiling, no ends
    assert math.isnan(lay.height_m) and math.isnan(lay.length_m)
    d = lay.to_dict()
    json.dumps(d, allow_nan=False)  # strict JSON: NaN is None
    assert d["height_m"] is None and d["length_m"] is None and d["camera_ceiling_m"] is None
    assert d["width_m"] == pytest.approx(2.0, abs=1e-6)
    assert to_jsonable(d) == d  # the CLI's writer changes nothing: its output is as before
    assert [w["points"] for w in d["walls"]] == [200, 200] and all(
        isinstance(w["points"], int) for w in d["walls"]
    )
