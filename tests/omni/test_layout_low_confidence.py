"""``camrange layout`` says a low confidence in one warning line on stderr, and still prints the room.

Without ceiling points the confidence counts the missing ceiling as 0 (``RoomLayout.confidence``), so
the floor's half is judged there: a clean floor-only mask with 30 of 1024 columns off scored 0.49 and
was warned about (sweep S1)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Equirectangular, Pose
from camrange.cli.layout import LOW_CONFIDENCE
from camrange.omni.boundaries import boundaries_from_mask, find_boundaries
from camrange.omni.layout import estimate_layout
from camrange.semantic import LABEL_IDS
from camrange.synth import Corridor, render


@pytest.fixture(scope="module")
def zone2(tmp_path_factory):
    """Zone 2 of the paper (2.0 m wide, 2.7 m high; Table 4), camera 1.6 m up: the panorama, its clean
    label mask, a floor-only one (ceiling labelled wall) with 30 columns' floor boundary moved 25 rows
    down, and a panorama of random grey levels, where no room is to be seen."""
    folder = tmp_path_factory.mktemp("zone2")
    rend = render(
        Corridor(2.0, 2.7, 20.0), Camera(Equirectangular(1024, 512), Pose(1.6)), position_m=(0.3, 2.0)
    )
    floor_only = rend.labels.copy()
    floor_only[floor_only == LABEL_IDS["ceiling"]] = LABEL_IDS["wall"]
    for u in range(100, 130):
        g = np.flatnonzero(floor_only[:, u] == LABEL_IDS["ground"])[0]
        floor_only[g : g + 25, u] = LABEL_IDS["wall"]
    noise = np.random.default_rng(0).integers(0, 256, (512, 1024, 3), dtype=np.uint8)
    cv2.imwrite(str(folder / "pano.png"), rend.image)
    cv2.imwrite(str(folder / "labels.png"), rend.labels)
    cv2.imwrite(str(folder / "floor_only.png"), floor_only)
    cv2.imwrite(str(folder / "noise.png"), noise)
    return folder


def test_the_cases_below_score_as_they_are_said_to(zone2):
    """Not thresholds met by chance: the noise scores far below, the floor-only mask just under 0.5."""
    noise = cv2.imread(str(zone2 / "noise.png"))
    boundaries = find_boundaries(noise)
    assert boundaries.ceiling_uv.shape[0] > 0
    assert estimate_layout(boundaries, 1.6).confidence < 0.2 * LOW_CONFIDENCE
    floor_only = cv2.imread(str(zone2 / "floor_only.png"), cv2.IMREAD_UNCHANGED)
    assert 0.45 < estimate_layout(boundaries_from_mask(floor_only), 1.6).confidence < LOW_CONFIDENCE


@pytest.mark.parametrize("json_out", [False, True])
def test_low_confidence_warns_and_still_prints(cli, zone2, json_out):
    args = ["layout", zone2 / "noise.png", "--camera-height-m", "1.6"]
    code, out, err = cli(*args, *(["--json"] if json_out else []))
    assert code == 0
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("camrange: warning: confidence 0.")
    assert lines[0].endswith(
        f"is below {LOW_CONFIDENCE}: the fitted room explains few of the boundary points; the finder may "
        "have taken furniture or floor patterns: check --picture, or give --mask or --corners"
    )
    if json_out:  # stdout stays one JSON document
        assert json.loads(out)["confidence"] < LOW_CONFIDENCE
    else:
        assert out.startswith("width ") and "confidence 0." in out


@pytest.mark.parametrize("mask", ["labels.png", "floor_only.png", None])
def test_a_clean_room_says_nothing(cli, zone2, mask):
    more = ["--mask", zone2 / mask] if mask else []
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", *more)
    assert code == 0 and err == ""
    assert out.startswith("width 2.0")


@pytest.mark.parametrize(
    ("confidence", "no_ceiling", "said"),
    [
        (0.49, True, None),  # the floor's half judged: 0.98
        (0.49, False, "confidence 0.49 is below 0.5: the fitted room explains few of the boundary points"),
        (
            0.2,
            True,
            "confidence 0.20 is below 0.25 (half of 0.5: there are no ceiling points): the fitted room "
            "explains few of the floor points",
        ),
        (0.25, True, None),
        (0.498, False, "confidence 0.498 is below 0.5: the fitted room explains few of the boundary points"),
        (
            0.2496,
            True,
            "confidence 0.2496 is below 0.25 (half of 0.5: there are no ceiling points): the fitted room "
            "explains few of the floor points",
        ),  # said as "0.50 is below 0.5" and "0.25 is below 0.25" (sweep S3)
    ],
)
def test_the_warning_says_the_threshold_it_applies(confidence, no_ceiling, said):
    """Without ceiling points it said "below 0.5" where it applied 0.25 (sweep S2)."""
    from camrange.cli.layout import low_confidence_warning

    got = low_confidence_warning(confidence, no_ceiling, "mask")
    assert got == (
        None
        if said is None
        else f"{said}; check the mask's floor, wall and ceiling labels (--picture draws the points used)"
    )
