"""Equirectangular columns far beyond the image have no longitude: their rays are NaN.

Reference values: column ``u`` is longitude ``((u + 0.5) / W - 0.5) * 2 pi``; the
panorama is periodic, so ``u + W`` is the same direction as ``u``; a float64 beyond
2^47 is not known to 1/32 px, so ``u = 1e300`` (which gave a finite ray) has no
longitude.
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Equirectangular
from camrange.camera.equirect import MAX_COLUMN_PX

CAM = Equirectangular(1024, 512)


@pytest.mark.parametrize("u", [1e300, -1e300, 1e17, 2.0**48, -(2.0**48)])
def test_a_column_without_longitude_unprojects_to_nan(u):
    assert np.isnan(CAM.unproject(np.array([u, 255.5]))).all()


def test_columns_outside_the_image_still_wrap():
    u = np.array([[767.5, 255.5], [767.5 + 1024, 255.5], [767.5 - 3 * 1024, 255.5]])
    rays = CAM.unproject(u)
    np.testing.assert_allclose(rays, np.tile([1.0, 0.0, 0.0], (3, 1)), atol=1e-12)
    near_limit = CAM.unproject(np.array([MAX_COLUMN_PX, 255.5]))
    assert np.isfinite(near_limit).all()  # 2^47 = 2^37 turns: still a column
    assert np.isnan(CAM.unproject(np.array([[np.nextafter(MAX_COLUMN_PX, np.inf), 255.5]]))).all()
