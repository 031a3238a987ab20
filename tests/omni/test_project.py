"""Reprojection: orientation conventions, closed-form pixel positions, round trips, masks, cache.

References used below:
- a direction at longitude lon, latitude lat seen by a level pinhole view looking at
  longitude 0 lands at u = cx + f tan(lon), v = cy - f tan(lat) / cos(lon) (central projection);
- rolling a view by r about its axis (right side down) turns the picture by r counter-clockwise:
  a point at distance a right of the centre moves to (cx + a cos r, cy - a sin r);
- an equirectangular panorama of a 180-degree fisheye covers longitudes [-90, 90]: half its columns;
- a centred fisheye whose image circle fills a square covers pi/4 of it.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from camrange.camera import Equirectangular, Fisheye, FovLinear, Pinhole, Pose, pinhole_from_fov
from camrange.errors import CamrangeError
from camrange.omni import project as P
from camrange.omni.cube import (
    CUBE_DICE_CELLS,
    CUBE_FACES,
    CubeMap,
    cube_face_camera,
    cube_to_equirect,
    equirect_to_cube,
    join_cube,
    split_cube,
)
from camrange.omni.project import from_equirect, remap, sampling_maps, to_equirect, valid_mask, view_rotation

PANO = Equirectangular(512, 256)


def field(d: np.ndarray) -> np.ndarray:
    """A smooth grey level on the sphere (continuous across the seam and the poles)."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return 128.0 + 60.0 * x + 40.0 * y + 25.0 * z + 20.0 * x * z - 15.0 * y * y


def pixel_grid(cam) -> np.ndarray:
    uu, vv = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
    return np.stack([uu, vv], axis=-1)


def smooth_pano(cam=PANO) -> np.ndarray:
    return field(cam.unproject(pixel_grid(cam))).astype(np.float32)


@functools.lru_cache(maxsize=2)
def pano_rays(width: int, height: int) -> np.ndarray:
    cam = Equirectangular(width, height)
    return cam.unproject(pixel_grid(cam))


def marker_pano(lon_deg: float, lat_deg: float, sigma_deg: float = 1.0, cam=PANO) -> np.ndarray:
    """A Gaussian spot (sigma_deg, cut at 3 sigma) centred on the direction (lon, lat)."""
    lon, lat = math.radians(lon_deg), math.radians(lat_deg)
    target = np.array([math.cos(lat) * math.sin(lon), -math.sin(lat), math.cos(lat) * math.cos(lon)])
    rays = pano_rays(cam.width, cam.height)
    angle = np.degrees(np.arccos(np.clip(rays @ target, -1.0, 1.0)))
    spot = 255.0 * np.exp(-0.5 * (angle / sigma_deg) ** 2)
    return np.where(angle < 3 * sigma_deg, spot, 0.0).astype(np.float32)


def centroid(img: np.ndarray) -> tuple[float, float]:
    w = img.astype(float)
    yy, xx = np.mgrid[: img.shape[0], : img.shape[1]]
    return float((xx * w).sum() / w.sum()), float((yy * w).sum() / w.sum())


# -- orientation convention ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("yaw", "pitch", "roll", "axis", "expected"),
    [
        (90, 0, 0, "z", (1, 0, 0)),  # yaw + right
        (-90, 0, 0, "z", (-1, 0, 0)),
        (180, 0, 0, "z", (0, 0, -1)),
        (0, 30, 0, "z", (0, math.sin(math.radians(30)), math.cos(math.radians(30)))),  # pitch + down (y down)
        (0, -90, 0, "z", (0, -1, 0)),  # zenith
        (0, 0, 30, "x", (math.cos(math.radians(30)), math.sin(math.radians(30)), 0)),  # right side down
    ],
)
def test_view_rotation_axes(yaw, pitch, roll, axis, expected):
    vec = {"x": np.array([1.0, 0, 0]), "z": np.array([0, 0, 1.0])}[axis]
    np.testing.assert_allclose(view_rotation(yaw, pitch, roll) @ vec, expected, atol=1e-12)


@pytest.mark.parametrize("angles", [(10, 20, 30), (-120, -45, 5), (200, 89, -60)])
def test_view_rotation_is_the_pose_rotation(angles):
    yaw, pitch, roll = angles
    level = Pose(1.0).rotation
    np.testing.assert_allclose(
        view_rotation(yaw, pitch, roll), level.T @ Pose(1.0, pitch, roll, yaw).rotation, atol=1e-12
    )


@pytest.mark.parametrize("name", ["yaw_deg", "pitch_deg", "roll_deg"])
def test_view_rotation_rejects_nan(name):
    with pytest.raises(CamrangeError, match=name):
        view_rotation(**{name: float("nan")})


@pytest.mark.parametrize(("lon", "lat"), [(0, 0), (20, 0), (-30, 15), (25, -20), (-40, -35)])
def test_marker_lands_at_the_central_projection_pixel(lon, lat):
    cam = pinhole_from_fov(100.0, None, 241, 241)
    view = from_equirect(marker_pano(lon, lat, 0.5, Equirectangular(2048, 1024)), cam)
    u = cam.cx + cam.fx * math.tan(math.radians(lon))
    v = cam.cy - cam.fy * math.tan(math.radians(lat)) / math.cos(math.radians(lon))
    cu, cv = centroid(view)
    assert abs(cu - u) < 0.3 and abs(cv - v) < 0.3, (cu, cv, u, v)


@pytest.mark.parametrize(("lon", "lat"), [(0, 0), (120, 30), (-150, -50), (179, 10), (60, 80)])
def test_view_centred_on_marker(lon, lat):
    """yaw_deg = longitude and pitch_deg = -latitude (pitch + down) centre the marker."""
    cam = pinhole_from_fov(60.0, None, 121, 121)
    cu, cv = centroid(from_equirect(marker_pano(lon, lat), cam, yaw_deg=lon, pitch_deg=-lat))
    assert abs(cu - 60.0) < 0.3 and abs(cv - 60.0) < 0.3


def test_roll_turns_the_picture_counter_clockwise():
    cam = pinhole_from_fov(90.0, None, 201, 201)
    a = cam.fx * math.tan(math.radians(20))
    cu, cv = centroid(from_equirect(marker_pano(20, 0), cam, roll_deg=30))
    r = math.radians(30)
    assert abs(cu - (cam.cx + a * math.cos(r))) < 0.3
    assert abs(cv - (cam.cy - a * math.sin(r))) < 0.3


# -- every camera model against the closed-form field -------------------------------------

CAMERAS = {
    "pinhole": pinhole_from_fov(100.0, 70.0, 96, 64),
    "pinhole_distorted": Pinhole(40.0, 40.0, 47.5, 31.5, 96, 64, k1=-0.2, k2=0.05, p1=0.001),
    "fov_linear": FovLinear(96, 64, 90.0, 60.0),
    "equidistant_180": Fisheye.from_fov("equidistant", 180.0, 80, 80),
    "equidistant_360": Fisheye.from_fov("equidistant", 360.0, 80, 80),
    "equisolid_220": Fisheye.from_fov("equisolid", 220.0, 80, 80),
    "stereographic_200": Fisheye.from_fov("stereographic", 200.0, 80, 80),
    "orthographic_180": Fisheye.from_fov("orthographic", 180.0, 80, 80),
    "kannala_brandt_190": Fisheye.from_fov("kannala_brandt", 190.0, 80, 80, (0.05, -0.01, 0.002, 0.0)),
    "cube": CubeMap(24),
    "equirect": Equirectangular(128, 64),
}


@pytest.mark.parametrize("name", list(CAMERAS))
@pytest.mark.parametrize("angles", [(0, 0, 0), (180, 0, 0), (35, -60, 20), (-100, 90, -10)])
def test_view_of_a_smooth_field_matches_the_field(name, angles):
    cam = CAMERAS[name]
    r = view_rotation(*angles)
    out = remap(smooth_pano(), PANO, cam, r, interpolation="bilinear", fill=-1)
    rays = cam.unproject(pixel_grid(cam)) @ r.T
    ok = np.isfinite(rays).all(axis=-1)
    assert (valid_mask(PANO, cam, r) == ok).all()
    assert (out[~ok] == -1).all()
    err = np.abs(out[ok] - field(rays[ok]))
    assert err.max() < 0.6, err.max()  # bilinear on a smooth field; no seam or pole artefact


@pytest.mark.parametrize(
    ("cam", "fraction"),
    [
        (Fisheye.from_fov("equidistant", 180.0, 200, 200), math.pi / 4),
        (Fisheye.from_fov("orthographic", 180.0, 200, 200), math.pi / 4),
        (cube_face_camera(50), 1.0),
    ],
)
def test_valid_fraction_closed_form(cam, fraction):
    assert valid_mask(PANO, cam).mean() == pytest.approx(fraction, abs=0.01)


# -- round trips ---------------------------------------------------------------------------


@pytest.mark.parametrize("angles", [(40, -20, 0), (170, 30, 15), (-90, -80, 0)])
def test_equirect_perspective_equirect_round_trip(angles):
    pano = smooth_pano()
    cam = pinhole_from_fov(100.0, None, 200, 200)
    view = from_equirect(pano, cam, *angles)
    back = to_equirect(view, cam, (512, 256), *angles, fill=np.nan)
    ok = np.isfinite(back)
    assert 0.05 < ok.mean() < 0.5
    assert np.abs(back[ok] - pano[ok]).mean() < 0.1
    assert np.abs(back[ok] - pano[ok]).max() < 1.5


@pytest.mark.parametrize(
    ("cam", "covered"),
    [
        (Fisheye.from_fov("equidistant", 180.0, 300, 300), 0.5),
        (Fisheye.from_fov("equisolid", 180.0, 300, 300), 0.5),
        (Fisheye.from_fov("stereographic", 180.0, 300, 300), 0.5),
        pytest.param(Fisheye.from_fov("orthographic", 180.0, 300, 300), 0.5, id="orthographic"),
        (Fisheye.from_fov("kannala_brandt", 180.0, 300, 300, (0.02, 0.001, 0.0, 0.0)), 0.5),
        (Fisheye.from_fov("equidistant", 360.0, 300, 300), 1.0),
    ],
)
def test_fisheye_equirect_round_trip(cam, covered):
    pano = smooth_pano()
    fish = from_equirect(pano, cam, pitch_deg=-90)  # looking at the zenith
    back = to_equirect(fish, cam, (512, 256), pitch_deg=-90, fill=np.nan)
    ok = np.isfinite(back)
    assert ok.mean() == pytest.approx(covered, abs=0.01)
    if cam.projection == "orthographic":  # r = sin(theta) has no resolution left at the horizon
        ok[PANO.lonlat(pixel_grid(PANO))[..., 1] < math.radians(20)] = False
    assert np.abs(back[ok] - pano[ok]).mean() < 0.25


def test_fisheye_to_perspective_via_the_generic_path():
    pano = smooth_pano()
    fish_cam = Fisheye.from_fov("equisolid", 190.0, 240, 240)
    fish = from_equirect(pano, fish_cam, yaw_deg=30)
    persp_cam = pinhole_from_fov(80.0, None, 100, 100)
    r = view_rotation(yaw_deg=25.0, pitch_deg=10.0)  # the perspective view inside the fisheye's frame
    persp = remap(fish, fish_cam, persp_cam, r)
    direct = from_equirect(pano, persp_cam, yaw_deg=0.0, pitch_deg=0.0, roll_deg=0.0)
    expected = remap(pano, PANO, persp_cam, view_rotation(30.0) @ r)
    assert np.abs(persp - expected).mean() < 0.3
    assert np.abs(persp - direct).mean() > 5  # the rotation matters: a wrong one would not pass


def test_equirect_to_equirect_reorients():
    pano = marker_pano(0, 0)
    turned = to_equirect(pano, PANO, (512, 256), yaw_deg=90)  # the old front is now at longitude +90
    cu, cv = centroid(turned)
    assert cu == pytest.approx(PANO.pixels_of_lonlat(np.radians([90.0, 0.0]))[0], abs=0.3)
    assert cv == pytest.approx(127.5, abs=0.3)


# -- cube maps -----------------------------------------------------------------------------


def test_cube_layouts_agree():
    pano = smooth_pano()
    dice = equirect_to_cube(pano, 32, "dice")
    strip = equirect_to_cube(pano, 32, "strip")
    faces = equirect_to_cube(pano, 32, "dict")
    assert dice.shape == (96, 128) and strip.shape == (32, 192)
    for i, k in enumerate(CUBE_FACES):
        c, r = CUBE_DICE_CELLS[k]
        np.testing.assert_array_equal(faces[k], strip[:, 32 * i : 32 * (i + 1)])
        np.testing.assert_array_equal(faces[k], dice[32 * r : 32 * (r + 1), 32 * c : 32 * (c + 1)])
        np.testing.assert_array_equal(split_cube(dice, "dice")[k], faces[k])
    np.testing.assert_array_equal(join_cube(faces, "dice"), dice)
    assert (dice[:32, :32] == 0).all()  # empty dice cell


@pytest.mark.parametrize(
    ("lon", "lat", "face", "where"),
    [
        (0, 0, "F", "centre"),
        (90, 0, "R", "centre"),
        (180, 0, "B", "centre"),
        (-90, 0, "L", "centre"),
        (0, 90, "U", "centre"),
        (0, -90, "D", "centre"),
        (0, 60, "U", "bottom"),  # U's bottom edge borders F (py360convert's orientation)
        (0, -60, "D", "top"),  # D's top edge borders F
        (180, 60, "U", "top"),
        (90, 60, "U", "right"),
    ],
)
def test_cube_face_orientation(lon, lat, face, where):
    faces = equirect_to_cube(marker_pano(lon, lat, 2.0), 64, "dict")
    assert max(faces, key=lambda k: faces[k].sum()) == face
    cu, cv = centroid(faces[face])
    c = 31.5
    if where == "centre":
        assert abs(cu - c) < 0.5 and abs(cv - c) < 0.5
    else:
        side = {"bottom": cv > c + 10, "top": cv < c - 10, "right": cu > c + 10}[where]
        assert side and abs((cu if where != "right" else cv) - c) < 0.5


def test_cube_round_trip():
    pano = smooth_pano()
    for layout in ("dice", "strip", "dict"):
        cube = equirect_to_cube(pano, 96, layout)
        back = cube_to_equirect(cube, (512, 256), layout)
        assert np.abs(back - pano).mean() < 0.1
        assert np.abs(back - pano).max() < 1.5  # seams: clamped to the face edge, within half a pixel


def test_cube_map_model_round_trip():
    cube = CubeMap(40)
    rng = np.random.default_rng(1)
    d = rng.normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    uv = cube.project(d)
    assert np.isfinite(uv).all()
    np.testing.assert_allclose(cube.unproject(uv), d, atol=1e-12)
    assert np.isnan(cube.project(np.zeros(3))).all()
    assert np.isnan(cube.unproject(np.array([-1.0, 0.0]))).all()


@pytest.mark.parametrize("d", [(-1.0, 0.0, 1.0), (1.0, -1.0, 0.0), (0.0, -1.0, -1.0), (1.0, 1.0, 1.0)])
def test_cube_edge_directions_keep_their_face(d):
    """On an edge between two faces (which the strip may not put side by side), a direction
    projects just inside one face, and unprojects to itself (float32 rounding included)."""
    cube = CubeMap(1024)
    d = np.array(d) / np.linalg.norm(d)
    uv = cube.project(d)
    inside = (uv[0] + 0.5) % 1024  # distance from the face's left edge (px)
    assert cube.edge_margin_px * 0.99 <= inside <= 1024 - cube.edge_margin_px * 0.99
    back = cube.unproject(uv.astype(np.float32).astype(np.float64))
    assert float(back @ d) > 1 - 1e-9


def test_cube_rejects_bad_shapes():
    with pytest.raises(CamrangeError, match="4:3"):
        split_cube(np.zeros((90, 100)), "dice")
    with pytest.raises(CamrangeError, match="6:1"):
        split_cube(np.zeros((10, 50)), "strip")
    with pytest.raises(CamrangeError, match="faces"):
        split_cube({"F": np.zeros((4, 4))}, "dict")
    with pytest.raises(ValueError, match="face_fov_deg"):
        CubeMap(8, 80.0)


# -- label masks ---------------------------------------------------------------------------


def label_pano() -> np.ndarray:
    rng = np.random.default_rng(3)
    small = rng.choice(np.array([0, 3, 5, 200], np.uint8), size=(16, 32))
    return np.kron(small, np.ones((16, 16), np.uint8))


@pytest.mark.parametrize("dtype", [np.uint8, np.int32, np.int64, np.uint16])
def test_masks_stay_label_valued(dtype):
    labels = label_pano().astype(dtype)
    ids = set(np.unique(labels).tolist())
    cam = Fisheye.from_fov("equidistant", 200.0, 120, 120)
    out = from_equirect(labels, cam, 20, -50, 10, interpolation="bicubic", mask=True, fill=0)
    assert out.dtype == dtype
    assert set(np.unique(out).tolist()) <= ids
    cube = equirect_to_cube(labels, 128, "dice", interpolation="bilinear", mask=True)
    assert set(np.unique(cube).tolist()) <= ids
    back = cube_to_equirect(cube, (512, 256), "dice", interpolation="bicubic", mask=True)
    assert set(np.unique(back).tolist()) <= ids
    band = slice(43, 213)  # |latitude| < 60 deg: near the poles the label blocks are singular
    assert (back[band] == labels[band]).mean() > 0.97  # nearest both ways: only block edges move


def test_without_mask_labels_blend():
    """The check above can fail: bilinear sampling of the same labels invents ids."""
    labels = label_pano()
    out = from_equirect(labels, pinhole_from_fov(90.0, None, 120, 120), 20, -10, interpolation="bilinear")
    assert not set(np.unique(out).tolist()) <= {0, 3, 5, 200}


def test_bool_mask():
    labels = label_pano() == 5
    out = from_equirect(labels, pinhole_from_fov(90.0, None, 64, 64), mask=True)
    assert out.dtype == bool and out.any() and not out.all()


def test_int64_image_needs_mask():
    with pytest.raises(CamrangeError, match="mask=True"):
        from_equirect(label_pano().astype(np.int64), cube_face_camera(8))


# -- images of any shape and dtype, fill, bad input ---------------------------------------


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32, np.float64])
@pytest.mark.parametrize("channels", [None, 1, 3, 4])
def test_dtype_and_channels_preserved(dtype, channels):
    pano = smooth_pano()
    img = pano if channels is None else np.repeat(pano[..., None], channels, axis=-1)
    out = from_equirect(img.astype(dtype), cube_face_camera(16))
    assert out.dtype == dtype
    assert out.shape == (16, 16) if channels is None else out.shape == (16, 16, channels)


def test_fill_and_valid_mask_of_a_fisheye_panorama():
    cam = Fisheye.from_fov("equidistant", 180.0, 100, 100)
    img = np.full((100, 100, 3), 200, np.uint8)
    pano = to_equirect(img, cam, (256, 128), fill=(1, 2, 3))
    valid = valid_mask(cam, Equirectangular(256, 128), view_rotation().T)
    assert valid.mean() == pytest.approx(0.5, abs=1 / 128)  # longitudes [-90, 90]
    assert (pano[~valid] == (1, 2, 3)).all()
    assert (pano[valid] == 200).all()


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: from_equirect(np.zeros((100, 150)), cube_face_camera(8)), "2:1"),
        (lambda: from_equirect(np.zeros((0, 0)), cube_face_camera(8)), "2:1|positive"),
        (lambda: to_equirect(np.zeros((10, 10)), pinhole_from_fov(60, None, 10, 10), (300, 100)), "2:1"),
        (lambda: remap(np.zeros((10, 12)), PANO, cube_face_camera(8)), "512x256"),
        (lambda: remap(np.zeros((256, 512)), PANO, cube_face_camera(8), interpolation="cubic"), "interp"),
        (lambda: remap(np.zeros((256, 512)), PANO, cube_face_camera(8), np.full((3, 3), np.nan)), "rotation"),
        (lambda: remap(np.zeros((256, 512)), PANO, cube_face_camera(8), 2 * np.eye(3)), "rotation"),
        (lambda: equirect_to_cube(np.zeros((64, 128)), 8, "cross"), "layout"),
        (lambda: to_equirect(np.zeros((8, 8), np.uint8), cube_face_camera(8), (32, 16), fill=300), "fill"),
        (lambda: to_equirect(np.zeros((8, 8), np.int16), cube_face_camera(8), (32, 16), fill=np.nan), "fill"),
        (lambda: from_equirect(np.zeros((64, 128)), cube_face_camera(8), pitch_deg=math.inf), "pitch_deg"),
    ],
)
def test_bad_input_raises_a_named_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# -- cache ---------------------------------------------------------------------------------


def test_maps_are_cached_and_keyed_by_cameras_rotation_and_family():
    P.clear_maps_cache()
    cam = cube_face_camera(16)
    a = sampling_maps(PANO, cam, view_rotation(10))
    assert sampling_maps(PANO, cube_face_camera(16), view_rotation(10)) is a  # equal frozen cameras
    assert sampling_maps(PANO, cam, view_rotation(10), "bicubic") is a  # one fixed-point set
    assert sampling_maps(PANO, cam, view_rotation(10), "nearest") is not a
    assert sampling_maps(PANO, cam, view_rotation(11)) is not a
    assert sampling_maps(PANO, cube_face_camera(17), view_rotation(10)) is not a
    info = P.maps_cache_info()
    assert info["hits"] == 2 and info["misses"] == 4 and info["entries"] == 4
    assert not a.map1.flags.writeable


def test_cache_is_bounded_in_bytes(monkeypatch):
    P.clear_maps_cache()
    first = sampling_maps(PANO, cube_face_camera(64))
    monkeypatch.setattr(P._CACHE, "max_bytes", int(first.nbytes * 2.5))
    for yaw in range(1, 6):
        sampling_maps(PANO, cube_face_camera(64), view_rotation(yaw))
    info = P.maps_cache_info()
    assert info["entries"] == 2 and info["bytes"] <= info["max_bytes"]
    P.clear_maps_cache()


# -- a longitude/latitude grid -------------------------------------------------------------


def grid_pano(step_deg: float = 30.0) -> np.ndarray:
    """White meridians and parallels every step_deg, 0.3 deg wide, on black (2048x1024)."""
    cam = Equirectangular(2048, 1024)
    ll = np.degrees(cam.lonlat(pixel_grid(cam)))
    near = lambda a: np.abs((a + step_deg / 2) % step_deg - step_deg / 2) < 0.15  # noqa: E731
    return np.where(near(ll[..., 0]) | near(ll[..., 1]), 255.0, 0.0).astype(np.float32)


def test_lonlat_grid_in_a_level_view():
    """Meridians are vertical lines at u = cx + f tan(lon); parallels pass column u at
    v = cy - f tan(lat) / cos(lon(u)) (central projection of the sphere's grid)."""
    cam = pinhole_from_fov(100.0, None, 301, 301)
    view = from_equirect(grid_pano(), cam)
    for lon in (-30.0, 0.0, 30.0):
        u = cam.cx + cam.fx * math.tan(math.radians(lon))
        col = view[:, round(u) - 2 : round(u) + 3]  # a straight vertical line, top to bottom
        assert (col.max(axis=1) > 60).mean() > 0.99
        peak = (col * np.arange(round(u) - 2, round(u) + 3)).sum() / col.sum()
        assert abs(peak - u) < 0.3
    between = cam.cx + cam.fx * math.tan(math.radians(15.0))  # no meridian there
    assert (view[:, round(between)] > 60).mean() < 0.05
    for lat in (-30.0, 30.0):
        for u in (60, 100, 200, 250):  # away from the meridians
            lon = math.atan((u - cam.cx) / cam.fx)
            v = cam.cy - cam.fy * math.tan(math.radians(lat)) / math.cos(lon)
            rows = np.arange(round(v) - 3, round(v) + 4)
            profile = view[rows, u]
            assert abs((profile * rows).sum() / profile.sum() - v) < 0.3
