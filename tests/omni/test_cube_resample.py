"""equirect_to_cube's banded, concurrent resampling equals a face-by-face remap, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from camrange.camera import Equirectangular
from camrange.omni import cube
from camrange.omni.cube import CUBE_FACES, cube_face_camera, equirect_to_cube, join_cube
from camrange.omni.project import sampling_maps, view_rotation


def reference(
    pano,
    face_w,
    layout,
    *,
    face_fov_deg=90.0,
    yaw_deg=0.0,
    pitch_deg=0.0,
    roll_deg=0.0,
    interpolation="bilinear",
    fill=0,
    mask=False,
):
    """Each face resampled on its own with its own maps (what equirect_to_cube must equal)."""
    interpolation = "nearest" if mask else interpolation
    src = Equirectangular(pano.shape[1], pano.shape[0])
    camera = cube_face_camera(face_w, face_fov_deg)
    r = view_rotation(yaw_deg, pitch_deg, roll_deg)
    faces = {
        k: sampling_maps(src, camera, r @ face_r, interpolation).apply(pano, interpolation, fill)
        for k, face_r in zip(CUBE_FACES, cube._FACE_R, strict=True)
    }
    return join_cube(faces, layout, fill)


def assert_identical(got, want):
    if isinstance(want, dict):
        assert list(got) == list(want)
        for k in want:
            assert_identical(got[k], want[k])
        return
    assert got.dtype == want.dtype and got.shape == want.shape
    assert np.array_equal(got, want), f"{np.count_nonzero(got != want)} values differ"


@pytest.mark.parametrize("layout", ["dice", "strip", "dict"])
@pytest.mark.parametrize("interpolation", ["bilinear", "bicubic", "nearest"])
def test_rotated_cube_equals_face_by_face(layout, interpolation):
    rng = np.random.default_rng(7)
    pano = rng.integers(0, 256, (256, 512, 3), dtype=np.uint8)
    kw = dict(yaw_deg=37.0, pitch_deg=-21.5, roll_deg=12.0, interpolation=interpolation, fill=9)
    for face_w in (48, 97):  # 97: bands of unequal height
        assert_identical(equirect_to_cube(pano, face_w, layout, **kw), reference(pano, face_w, layout, **kw))


@pytest.mark.parametrize("interpolation", ["bilinear", "bicubic", "nearest"])
def test_upright_cube_equals_face_by_face(interpolation):
    rng = np.random.default_rng(3)
    pano = rng.integers(0, 256, (512, 1024, 3), dtype=np.uint8)
    for layout in ("dice", "strip", "dict"):
        for yaw in (0.0, 90.0, -180.0):
            kw = dict(yaw_deg=yaw, interpolation=interpolation)
            assert_identical(equirect_to_cube(pano, 96, layout, **kw), reference(pano, 96, layout, **kw))


def test_faces_of_several_bands():
    assert cube._band_rows(300) == 218  # two bands, 218 and 82 rows
    rng = np.random.default_rng(11)
    pano = rng.integers(0, 256, (400, 800, 3), dtype=np.uint8)
    kw = dict(yaw_deg=-75.0, pitch_deg=14.0, roll_deg=-8.0, face_fov_deg=95.0)
    assert_identical(equirect_to_cube(pano, 300, "dice", **kw), reference(pano, 300, "dice", **kw))


def test_bands_of_maps_keep_their_invalid_pixels():
    # a narrow pinhole source sees a small part of each cube face: most pixels are fill
    from camrange.camera import pinhole_from_fov

    src = pinhole_from_fov(60.0, None, 64, 48)
    maps = sampling_maps(src, cube_face_camera(50), view_rotation(20.0, 10.0, 0.0), "bilinear")
    assert 0 < maps.invalid_index.size < 2500
    image = np.random.default_rng(2).integers(0, 256, (48, 64), dtype=np.uint8)
    want = maps.apply(image, "bilinear", fill=77)
    got = np.empty_like(want)
    for r0 in range(0, 50, 7):
        cube._rows_of(maps, r0, min(50, r0 + 7)).apply(image, "bilinear", 77, out=got[r0 : r0 + 7])
    assert_identical(got, want)


@pytest.mark.parametrize(
    "pano",
    [
        np.random.default_rng(0).integers(0, 256, (128, 256), dtype=np.uint8),
        np.random.default_rng(1).integers(0, 256, (128, 256, 1), dtype=np.uint8),
        np.random.default_rng(2).random((128, 256, 4), dtype=np.float32),
        np.random.default_rng(3).integers(0, 60000, (128, 256, 2), dtype=np.uint16),
    ],
    ids=["grey", "one-channel", "float32x4", "uint16x2"],
)
def test_dtypes_and_channels(pano):
    tilted = dict(pitch_deg=30.0, roll_deg=-40.0, interpolation="bicubic")
    for kw in ({}, dict(yaw_deg=90.0, fill=0.5), tilted):
        for layout in ("dice", "dict"):
            assert_identical(equirect_to_cube(pano, 40, layout, **kw), reference(pano, 40, layout, **kw))


@pytest.mark.parametrize("dtype", [np.bool_, np.int32, np.int64, np.uint8])
def test_masks(dtype):
    labels = np.random.default_rng(5).integers(0, 2 if dtype == np.bool_ else 7, (128, 256)).astype(dtype)
    for kw in ({}, dict(yaw_deg=-90.0), dict(yaw_deg=12.0, pitch_deg=80.0, roll_deg=5.0)):
        kw = dict(kw, mask=True, interpolation="bilinear", fill=1)
        for layout in ("dice", "strip"):
            assert_identical(equirect_to_cube(labels, 33, layout, **kw), reference(labels, 33, layout, **kw))


def test_per_channel_fill_of_the_empty_dice_cells():
    pano = np.random.default_rng(4).integers(0, 256, (64, 128, 3), dtype=np.uint8)
    dice = equirect_to_cube(pano, 16, "dice", fill=(1, 2, 3))
    assert_identical(dice, reference(pano, 16, "dice", fill=(1, 2, 3)))
    assert dice[:16, :16].reshape(-1, 3).tolist() == [[1, 2, 3]] * 256
