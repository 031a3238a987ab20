"""``camrange layout`` says a low confidence in one warning line on stderr, and still prints the room."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Equirectangular, Pose
from camrange.cli.layout import LOW_CONFIDENCE
from camrange.omni.boundaries import boundaries_from_mask
from camrange.omni.layout import estimate_layout
from camrange.semantic import LABEL_IDS
from camrange.synth import Corridor, render


@pytest.fixture(scope="module")
def zone2(tmp_path_factory):
    """Zone 2 of the paper (2.0 m wide, 2.7 m high; Table 4), camera 1.6 m up: the panorama, its clean
    label mask, and a spoilt one (no ceiling, and wall patches in the floor of 700 of 1024 columns:
    floor-wall points at random rows)."""
    folder = tmp_path_factory.mktemp("zone2")
    rend = render(
        Corridor(2.0, 2.7, 20.0), Camera(Equirectangular(1024, 512), Pose(1.6)), position_m=(0.3, 2.0)
    )
    spoilt = rend.labels.copy()
    spoilt[spoilt == LABEL_IDS["ceiling"]] = LABEL_IDS["wall"]
    rng = np.random.default_rng(0)
    for u in rng.choice(1024, 700, replace=False):
        ground = np.flatnonzero(spoilt[:, u] == LABEL_IDS["ground"])
        spoilt[ground[0] : rng.integers(ground[0] + 5, ground[-1] - 5), u] = LABEL_IDS["wall"]
    cv2.imwrite(str(folder / "pano.png"), rend.image)
    cv2.imwrite(str(folder / "labels.png"), rend.labels)
    cv2.imwrite(str(folder / "spoilt.png"), spoilt)
    return folder


def test_the_spoilt_mask_scores_low(zone2):
    """The case below is one the fit itself scores low (not a threshold met by chance)."""
    labels = cv2.imread(str(zone2 / "spoilt.png"), cv2.IMREAD_UNCHANGED)
    assert estimate_layout(boundaries_from_mask(labels), 1.6).confidence < 0.8 * LOW_CONFIDENCE


@pytest.mark.parametrize("json_out", [False, True])
def test_low_confidence_warns_and_still_prints(cli, zone2, json_out):
    args = ["layout", zone2 / "pano.png", "--camera-height-m", "1.6", "--mask", zone2 / "spoilt.png"]
    code, out, err = cli(*args, *(["--json"] if json_out else []))
    assert code == 0
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("camrange: warning: confidence 0.")
    assert f"is below {LOW_CONFIDENCE}" in lines[0] and "check the mask" in lines[0]
    if json_out:  # stdout stays one JSON document
        assert json.loads(out)["confidence"] < LOW_CONFIDENCE
    else:
        assert out.startswith("width ") and "confidence 0." in out


@pytest.mark.parametrize("source", ["mask", "auto"])
def test_a_clean_room_says_nothing(cli, zone2, source):
    more = ["--mask", zone2 / "labels.png"] if source == "mask" else []
    code, out, err = cli("layout", zone2 / "pano.png", "--camera-height-m", "1.6", *more)
    assert code == 0 and err == ""
    assert out.startswith("width 2.0")
