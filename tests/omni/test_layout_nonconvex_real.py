"""The two real annotated rooms (both L-shaped) through the dense point fit, from their own boundary.

The annotated corners (``--corners``) are the annotation's own answer: the room polygon's bounding box
in the room's axes. Its boundary sampled once per column (what a perfect boundary finder or a label
mask would give) must measure the same room through the point fit, which before it knew non-convex
rooms kept the convex part of each L (benchmarks/layout_real.py, row "fit limit": example.jpg length
-40.2 %, demo.png width -47.6 %).
"""

from __future__ import annotations

import numpy as np
import pytest

from camrange.omni.layout import Boundaries, estimate_layout, predicted_boundaries
from camrange.omni.layout_io import read_layout_json
from tests.conftest import data_path

# (folder, annotation, width, length, height in m): what `camrange layout PANO --corners JSON
# --camera-height-m H` gives for them (the annotation's own camera height: 2.8 m and 1.6 m)
ROOMS = [
    ("layoutmp3d_example", "example.json", 6.472, 10.830, 4.880),  # LayoutMP3D's example, 8 corners
    ("lgt_demo", "demo.json", 2.848, 5.271, 2.981),  # LGT-Net's demo, 6 corners
]


def column_boundaries(truth, width, height, half_rows=False):
    """The annotated room's floor and ceiling boundary, one point per column (NaN columns left out)."""
    f, c = predicted_boundaries(truth, width, height)
    f, c = f[np.isfinite(f).all(axis=1)], c[np.isfinite(c).all(axis=1)]
    if half_rows:  # a label mask's boundary: between two pixel rows
        f[:, 1], c[:, 1] = np.floor(f[:, 1]) + 0.5, np.floor(c[:, 1]) + 0.5
    return Boundaries(f, c, width, height, "dense")


@pytest.mark.parametrize("half_rows", [False, True], ids=["exact", "mask rows"])
@pytest.mark.parametrize(
    ("folder", "name", "width_m", "length_m", "height_m"), ROOMS, ids=["example", "demo"]
)
def test_an_annotated_l_shaped_room_from_its_dense_boundary(
    folder, name, width_m, length_m, height_m, half_rows
):
    ann = read_layout_json(data_path("pano", folder, name))
    truth = estimate_layout(ann.boundaries, ann.camera_height_m)
    assert (truth.width_m, truth.length_m, truth.height_m) == pytest.approx(
        (width_m, length_m, height_m), abs=5e-4
    )
    b = column_boundaries(truth, ann.boundaries.width, ann.boundaries.height, half_rows)
    lay = estimate_layout(b, ann.camera_height_m)
    rel = 0.01 if half_rows else 5e-4  # the sizes above are rounded to the millimetre
    assert (lay.width_m, lay.length_m, lay.height_m) == pytest.approx((width_m, length_m, height_m), rel=rel)
    # every annotated wall is found, at its distance and bearing
    found, annotated = (
        sorted((round(w.bearing_deg) % 360, w.distance_m) for w in x.walls) for x in (lay, truth)
    )
    np.testing.assert_allclose(found, annotated, atol=0.01 * max(d for _, d in annotated))
    assert lay.footprint_m is not None and lay.footprint_m.shape == truth.footprint_m.shape
