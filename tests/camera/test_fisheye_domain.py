"""radius_of_angle / angle_of_radius outside their domain: NaN, as the FOV helpers give."""

from __future__ import annotations

from typing import get_args

import numpy as np
import pytest

from camrange.camera import FISHEYE_PROJECTIONS, Fisheye, angle_of_radius, radius_of_angle
from camrange.camera.fisheye import FisheyeProjection

K = (0.01, -0.002, 0.0, 0.0)  # a rising Kannala-Brandt curve (its slope stays > 0 to pi)


@pytest.mark.parametrize("projection", get_args(FisheyeProjection))
def test_negative_angles_and_radii_are_nan(projection) -> None:
    # an off-axis angle and an image radius are >= 0: the odd mappings gave -g(theta) before
    r = radius_of_angle(projection, np.array([-0.3, np.nan, 0.0, 0.3]), K)
    assert np.isnan(r[:2]).all() and r[2] == 0.0 and r[3] > 0
    t = angle_of_radius(projection, np.array([-0.3, np.nan, 0.0, 0.3]), K)
    assert np.isnan(t[:2]).all() and t[2] == 0.0 and t[3] > 0
    # the round trip on the domain (closed forms: theta = g^-1(g(theta)))
    theta = np.linspace(0.0, 1.2, 7)
    np.testing.assert_allclose(
        angle_of_radius(projection, radius_of_angle(projection, theta, K), K), theta, atol=1e-9
    )


def test_the_closed_forms_are_four_of_the_five_names() -> None:
    # kannala_brandt has k1..k4, so no parameter-free pair: the helpers still take it
    assert set(FISHEYE_PROJECTIONS) == set(get_args(FisheyeProjection)) - {"kannala_brandt"}


@pytest.mark.parametrize("projection", ["equidistant", "equisolid", "stereographic", "kannala_brandt"])
def test_the_camera_is_unchanged_on_its_own_rays(projection) -> None:
    cam = Fisheye.from_fov(projection, 180.0, 64, 64, K if projection == "kannala_brandt" else (0.0,) * 4)
    uv = np.stack(np.meshgrid(np.arange(64.0), np.arange(64.0)), -1).reshape(-1, 2)
    rays = cam.unproject(uv)
    seen = np.isfinite(rays).all(-1)
    assert seen.mean() > 0.7
    np.testing.assert_allclose(cam.project(rays[seen]), uv[seen], atol=1e-7)
