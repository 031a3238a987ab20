"""``camrange convert`` through main() (and once through a subprocess)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Equirectangular, Fisheye, Pose, load_camera, save_camera

ENTRY = "import sys; from camrange.cli import main; sys.exit(main())"


def pano_image(h: int = 128) -> np.ndarray:
    """A smooth colour panorama (continuous on the sphere) as uint8."""
    cam = Equirectangular(2 * h, h)
    uu, vv = np.meshgrid(np.arange(2 * h, dtype=float), np.arange(h, dtype=float))
    d = cam.unproject(np.stack([uu, vv], -1))
    chans = [128 + 100 * d[..., 0], 128 + 100 * d[..., 1], 128 + 100 * d[..., 2]]
    return np.stack(chans, -1).round().astype(np.uint8)


def marker_image(lon_deg: float, lat_deg: float, h: int = 512) -> np.ndarray:
    cam = Equirectangular(2 * h, h)
    uu, vv = np.meshgrid(np.arange(2 * h, dtype=float), np.arange(h, dtype=float))
    d = cam.unproject(np.stack([uu, vv], -1))
    lon, lat = math.radians(lon_deg), math.radians(lat_deg)
    t = np.array([math.cos(lat) * math.sin(lon), -math.sin(lat), math.cos(lat) * math.cos(lon)])
    angle = np.degrees(np.arccos(np.clip(d @ t, -1, 1)))
    return np.where(angle < 2.0, 255.0 * np.exp(-0.5 * (angle / 0.7) ** 2), 0).round().astype(np.uint8)


@pytest.fixture
def pano_path(tmp_path):
    path = tmp_path / "pano.png"
    cv2.imwrite(str(path), pano_image())
    return path


def test_equirect_to_fisheye_json(cli, tmp_path, pano_path):
    out = tmp_path / "fish.png"
    code, stdout, err = cli(
        "convert",
        pano_path,
        "--to",
        "fisheye",
        "--fov-deg",
        "180",
        "--pitch-deg",
        "-90",
        "--size",
        "100x100",
        "-o",
        out,
        "--json",
    )
    assert code == 0, err
    doc = json.loads(stdout)
    assert doc["size_wh"] == [100, 100] and doc["to"] == "fisheye" and doc["pitch_deg"] == -90.0
    assert doc["camera"]["model"] == "fisheye" and doc["camera"]["intrinsics"]["projection"] == "equidistant"
    assert doc["valid_fraction"] == pytest.approx(math.pi / 4, abs=0.01)  # circle in its square
    img = cv2.imread(str(out))
    assert img.shape == (100, 100, 3)
    assert (img[0, 0] == 0).all()  # corner outside the image circle: the fill value
    # the zenith (y = -1 in the camera frame: green channel 128 - 100) is at the circle's centre
    assert abs(int(img[50, 50, 1]) - 28) <= 2


def test_default_size_keeps_the_resolution(cli, tmp_path, pano_path):
    out = tmp_path / "p.png"
    code, stdout, _ = cli("convert", pano_path, "--to", "perspective", "--fov-deg", "90", "-o", out, "--json")
    assert code == 0
    side = round(2 * (256 / (2 * math.pi)) * math.tan(math.radians(45)))  # 2 f tan(fov/2), f = W / 2 pi
    assert json.loads(stdout)["size_wh"] == [side, side]


@pytest.mark.parametrize(("lon", "lat"), [(30, 10), (-60, -25)])
def test_view_centred_on_a_marker_through_the_cli(cli, tmp_path, lon, lat):
    src, out = tmp_path / "m.png", tmp_path / "v.png"
    cv2.imwrite(str(src), marker_image(lon, lat))
    code, _, err = cli(
        "convert",
        src,
        "--to",
        "perspective",
        "--fov-deg",
        "60",
        "--size",
        "121x121",
        "--yaw-deg",
        lon,
        "--pitch-deg",
        -lat,
        "-o",
        out,
    )
    assert code == 0, err
    v = cv2.imread(str(out), cv2.IMREAD_UNCHANGED).astype(float)
    yy, xx = np.mgrid[:121, :121]
    assert abs((xx * v).sum() / v.sum() - 60) < 0.5 and abs((yy * v).sum() / v.sum() - 60) < 0.5


@pytest.mark.parametrize(("layout", "shape"), [("dice", (96, 128, 3)), ("strip", (32, 192, 3))])
def test_cube_round_trip_through_the_cli(cli, tmp_path, pano_path, layout, shape):
    cube, back = tmp_path / "cube.png", tmp_path / "back.png"
    code, _, err = cli("convert", pano_path, "--to", "cube", "--layout", layout, "--size", "32", "-o", cube)
    assert code == 0, err
    assert cv2.imread(str(cube)).shape == shape
    code, _, err = cli("convert", cube, "--from", "cube", "--to", "equirect", "--size", "256x128", "-o", back)
    assert code == 0, err
    diff = np.abs(cv2.imread(str(back)).astype(float) - pano_image())
    assert diff.mean() < 1.5  # a 32 px face holds less detail than the 256 px panorama


def test_fisheye_round_trip_with_a_camera_file(cli, tmp_path, pano_path):
    fish, back, cam_file = tmp_path / "f.png", tmp_path / "b.png", tmp_path / "cam.json"
    code, _, _ = cli(
        "convert",
        pano_path,
        "--to",
        "fisheye",
        "--projection",
        "equisolid",
        "--fov-deg",
        "200",
        "--size",
        "160x160",
        "--yaw-deg",
        "40",
        "-o",
        fish,
    )
    assert code == 0
    save_camera(Camera(Fisheye.from_fov("equisolid", 200.0, 80, 80), Pose(1.0)), cam_file)  # scaled to 160
    code, stdout, err = cli(
        "convert",
        fish,
        "--from",
        "fisheye",
        "--from-camera",
        cam_file,
        "--to",
        "equirect",
        "--size",
        "256x128",
        "--yaw-deg",
        "40",
        "-o",
        back,
        "--valid-out",
        tmp_path / "valid.png",
        "--json",
    )
    assert code == 0, err
    valid = cv2.imread(str(tmp_path / "valid.png"), cv2.IMREAD_UNCHANGED) == 255
    assert json.loads(stdout)["valid_fraction"] == pytest.approx(valid.mean())
    # closed form: the fisheye sees exactly the directions within 100 deg of its axis (longitude 40)
    cam = Equirectangular(256, 128)
    uu, vv = np.meshgrid(np.arange(256.0), np.arange(128.0))
    axis = np.array([math.sin(math.radians(40)), 0.0, math.cos(math.radians(40))])
    off_axis = np.degrees(np.arccos(np.clip(cam.unproject(np.stack([uu, vv], -1)) @ axis, -1, 1)))
    clear = np.abs(off_axis - 100.0) > 1.5  # away from the circle's edge
    assert (valid[clear] == (off_axis[clear] < 100.0)).all()
    diff = np.abs(cv2.imread(str(back)).astype(float) - pano_image())[valid]
    assert diff.mean() < 1.5


def test_label_mask_stays_label_valued(cli, tmp_path):
    blocks = np.random.default_rng(0).choice([1, 2, 4, 7], (8, 16))
    labels = np.kron(blocks, np.ones((16, 16))).astype(np.uint8)
    src, out = tmp_path / "labels.png", tmp_path / "out.png"
    cv2.imwrite(str(src), labels)
    args = ("convert", src, "--to", "fisheye", "--fov-deg", "220", "--interpolation", "bicubic")
    code, _, _ = cli(*args, "--mask", "--size", "90x90", "-o", out)
    assert code == 0
    got = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert got.ndim == 2 and set(np.unique(got).tolist()) <= {0, 1, 2, 4, 7}
    code, _, _ = cli(*args, "--size", "90x90", "-o", out)
    assert not set(np.unique(cv2.imread(str(out), cv2.IMREAD_UNCHANGED)).tolist()) <= {0, 1, 2, 4, 7}


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["SQUARE", "--to", "fisheye"], "2:1"),
        (["MISSING", "--to", "fisheye"], "cannot read"),
        (["GARBAGE", "--to", "fisheye"], "cannot read"),
        (["PANO", "--to", "fisheye", "--fov-deg", "nan"], "--fov-deg"),
        (["PANO", "--to", "fisheye", "--yaw-deg", "nan"], "--yaw-deg"),
        (["PANO", "--to", "fisheye", "--pitch-deg", "inf"], "--pitch-deg"),
        (["PANO", "--to", "fisheye", "--fov-deg", "400"], "--fov-deg"),
        (["PANO", "--to", "fisheye", "--projection", "orthographic", "--fov-deg", "200"], "orthographic"),
        (["PANO", "--to", "perspective", "--fov-deg", "180"], "perspective"),
        (["PANO", "--to", "equirect", "--size", "300x100"], "2:1"),
        (["PANO", "--to", "cube", "--size", "100x60"], "cube"),
        (["PANO", "--to", "fisheye", "--size", "12by3"], "--size"),
        (["SQUARE", "--from", "cube", "--to", "equirect"], "cube map"),
        (["SQUARE", "--from", "fisheye", "--from-fov-deg", "nan"], "--from-fov-deg"),
        (["SQUARE", "--from", "perspective", "--from-camera", "CAMERA"], "not a perspective"),
        (["PANO", "--to", "fisheye", "--out-ext"], "image type"),
        (["PANO", "--to", "fisheye", "--fill", "300"], "fill"),
        (["PANO", "--to", "perspective", "--camera-out", "c.json"], "--height-m"),
        (["PANO", "--to", "perspective", "--height-m", "1.6"], "--camera-out"),
        (["PANO", "--to", "cube", "--camera-out", "c.json", "--height-m", "1.6"], "six cameras"),
        (["SQUARE", "--from", "fisheye", "--camera-out", "c.json", "--height-m", "1.6"], "--from equirect"),
        (["PANO", "--to", "perspective", "--camera-out", "c.json", "--height-m", "-1"], "height_m"),
        (
            [
                "PANO",
                "--to",
                "perspective",
                "--camera-out",
                "c.json",
                "--height-m",
                "1",
                "--pitch-deg",
                "120",
            ],
            "pitch",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(cli, tmp_path, pano_path, args, needle):
    square, garbage = tmp_path / "square.png", tmp_path / "garbage.png"
    cv2.imwrite(str(square), np.zeros((50, 50), np.uint8))
    garbage.write_text("not an image")
    save_camera(Camera(Fisheye.from_fov("equidistant", 180.0, 50, 50), Pose(1.0)), tmp_path / "cam.json")
    names = {
        "SQUARE": square,
        "MISSING": tmp_path / "missing.png",
        "GARBAGE": garbage,
        "PANO": pano_path,
        "CAMERA": tmp_path / "cam.json",
    }
    out = tmp_path / ("o.xyz" if "--out-ext" in args else "o.png")
    argv = [str(names.get(a, a)) for a in args if a != "--out-ext"]
    code, _, err = cli("convert", *argv, "-o", out)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err
    assert not out.exists()


def test_pose_of_a_view_is_the_panoramas_angles():
    # the frame change from the panorama (x right, y down, z forward) to the ground
    # frame (x right, y forward, z up), times the view's rotation, is the pose's
    from camrange.omni.project import view_rotation

    to_ground = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    rng = np.random.default_rng(0)
    for yaw, pitch, roll in zip(
        rng.uniform(-180, 180, 50), rng.uniform(-90, 90, 50), rng.uniform(-90, 90, 50), strict=True
    ):
        np.testing.assert_allclose(
            Pose(1.0, pitch, roll, yaw).rotation, to_ground @ view_rotation(yaw, pitch, roll), atol=1e-12
        )


@pytest.mark.parametrize(
    ("to", "extra"), [("perspective", ["--fov-deg", "90"]), ("fisheye", ["--fov-deg", "180"])]
)
def test_camera_out_measures_a_ground_point_in_the_view(cli, tmp_path, to, extra):
    # a level panorama from 1.6 m shows a marker on the ground 1 m right, 6 m ahead:
    # its direction is (1, 1.6, 6) in the panorama frame (y down), i.e. azimuth
    # atan(1/6) and elevation -atan(1.6 / hypot(1, 6)); the view looks 25 deg down
    # and 15 deg right, its camera file must put the marker back at (1, 6) m
    lon = math.degrees(math.atan2(1.0, 6.0))
    lat = -math.degrees(math.atan2(1.6, math.hypot(1.0, 6.0)))
    src, out, cam_file = tmp_path / "m.png", tmp_path / "v.png", tmp_path / "view.json"
    cv2.imwrite(str(src), marker_image(lon, lat, h=1024))
    args = [
        "--to",
        to,
        *extra,
        "--size",
        "641x481",
        "--yaw-deg",
        "15",
        "--pitch-deg",
        "25",
        "--roll-deg",
        "3",
    ]
    code, stdout, err = cli(
        "convert", src, *args, "--camera-out", cam_file, "--height-m", "1.6", "-o", out, "--json"
    )
    assert code == 0, err
    assert json.loads(stdout)["camera_out"] == str(cam_file)
    camera = load_camera(cam_file)
    assert (camera.pose.height_m, camera.pose.yaw_deg, camera.pose.pitch_deg, camera.pose.roll_deg) == (
        1.6,
        15,
        25,
        3,
    )
    v = cv2.imread(str(out), cv2.IMREAD_UNCHANGED).astype(float)
    yy, xx = np.mgrid[: v.shape[0], : v.shape[1]]
    centroid = np.array([(xx * v).sum() / v.sum(), (yy * v).sum() / v.sum()])
    lateral, forward = camera.ground_point(centroid)
    assert lateral == pytest.approx(1.0, abs=0.03) and forward == pytest.approx(6.0, rel=0.01)


def test_subprocess(tmp_path, pano_path):
    out = tmp_path / "cube.png"
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            ENTRY,
            "convert",
            str(pano_path),
            "--to",
            "cube",
            "--size",
            "16",
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    assert cv2.imread(str(out)).shape == (48, 64, 3)
    run = subprocess.run(
        [sys.executable, "-c", ENTRY, "convert", str(out), "--to", "fisheye", "-o", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "2:1" in run.stderr


def _square(tmp_path, n: int = 64):
    path = tmp_path / "square.png"
    cv2.imwrite(str(path), np.full((n, n, 3), 90, np.uint8))
    return path


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        # a field of view out of its model's range, named with the range (was ZeroDivisionError)
        (
            ["SQUARE", "--from", "fisheye", "--from-fov-deg", "0"],
            "(0, 360] for an equidistant fisheye, got 0",
        ),
        (
            ["SQUARE", "--from", "fisheye", "--from-projection", "orthographic", "--from-fov-deg", "181"],
            "--from-fov-deg must be in (0, 180] for an orthographic fisheye, got 181",
        ),
        (
            ["SQUARE", "--from", "fisheye", "--from-projection", "stereographic", "--from-fov-deg", "360"],
            "(0, 359.64] for a stereographic fisheye",
        ),
        # a numpy warning and "fx ... got inf", a silent 16x8 image, "fx ... got -56.4" before
        *(
            (
                ["SQUARE", "--from", "perspective", "--to", "equirect", "--from-fov-deg", fov],
                f"--from-fov-deg must be in (0, 180) for a perspective image, got {fov}",
            )
            for fov in ("0", "180", "200", "-5")
        ),
        (["PANO", "--to", "cube", "--fov-deg", "60"], "--fov-deg must be in [90, 180) for cube faces"),
        # the size derived from the input's resolution is bounded (these hung, taking GBs)
        (["PANO", "--to", "perspective", "--fov-deg", "179.99"], "give --size"),
        (["SQUARE", "--from", "fisheye", "--from-fov-deg", "1"], "give --size"),
        (["SQUARE", "--from", "fisheye", "--from-fov-deg", "1e-9"], "--from-fov-deg 1e-09 on a"),  # 3.7e12 px
        (["PANO", "--to", "cube", "--fov-deg", "179"], "give --size"),
        (["SQUARE", "--from", "perspective", "--from-fov-deg", "0.01", "--to", "equirect"], "give --size"),
    ],
)
def test_fields_of_view_and_derived_sizes_are_checked(cli, tmp_path, pano_path, args, needle):
    names = {"SQUARE": _square(tmp_path), "PANO": pano_path}
    out = tmp_path / "o.png"
    code, _, err = cli("convert", *[str(names.get(a, a)) for a in args], "-o", out)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("camrange: error: ") and needle in lines[0], err
    assert not out.exists()


def test_derived_size_error_names_the_size_and_an_explicit_size_lifts_it(cli, tmp_path, pano_path):
    code, _, err = cli(
        "convert", pano_path, "--to", "perspective", "--fov-deg", "179", "-o", tmp_path / "o.png"
    )
    # f = 256 / 2 pi px per radian; 2 f tan(89.5 deg) = 9337.6 px a side: over 8192 x 8192 in all
    assert code == 2 and "9338x9338 px" in err and "--size" in err
    code, out, err = cli(
        "convert",
        pano_path,
        "--to",
        "perspective",
        "--fov-deg",
        "179",
        "--size",
        "32",
        "-o",
        tmp_path / "o.png",
    )
    assert code == 0, err
    fish = _square(tmp_path)
    code, out, err = cli(
        "convert",
        fish,
        "--from",
        "fisheye",
        "--from-fov-deg",
        "1",
        "--size",
        "16",
        "-o",
        tmp_path / "f.png",
        "--json",
    )
    assert code == 0 and json.loads(out)["size_wh"] == [16, 16], err


def test_an_output_that_is_a_folder_is_refused_before_the_work(cli, tmp_path, pano_path):
    folder = tmp_path / "o.png"
    folder.mkdir()
    code, _, err = cli("convert", pano_path, "-o", folder)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--output" in err and "is a folder" in err


def test_a_field_of_view_for_an_equirect_side_is_said_to_have_no_effect(cli, tmp_path, pano_path):
    out = tmp_path / "back.png"
    code, _, err = cli(
        "convert", pano_path, "--to", "equirect", "--fov-deg", "120", "--size", "64x32", "-o", out
    )
    assert code == 0 and out.is_file()
    assert err == "camrange: warning: --fov-deg has no effect: an equirect image sees the whole sphere\n"


@pytest.mark.parametrize("size", [(640, 480), (1, 1), (333, 251)])
def test_to_equirect_without_size_is_exactly_two_to_one(cli, tmp_path, size):
    """The derived panorama's height is rounded once (rounding 2 pi f and pi f apart gave 2011x1005)."""
    image = tmp_path / "p.png"
    cv2.imwrite(str(image), np.full((size[1], size[0], 3), 90, np.uint8))
    out = tmp_path / "o.png"
    code, _, err = cli("convert", image, "--from", "perspective", "--to", "equirect", "-o", out)
    assert code == 0, err
    h, w = cv2.imread(str(out)).shape[:2]
    assert w == 2 * h


def _with_orientation(path, bgr: np.ndarray, orientation: int):
    """Write *bgr* as stored pixels with an EXIF Orientation tag (274), by Pillow, not OpenCV."""
    image = pytest.importorskip("PIL.Image")
    exif = image.Exif()
    exif[0x0112] = orientation  # EXIF 2.32, tag 274: 6 = turn 90 deg clockwise to view, 8 = anticlockwise
    image.fromarray(np.ascontiguousarray(bgr[..., ::-1])).save(path, quality=95, exif=exif.tobytes())
    return path


def test_the_input_is_turned_upright_by_its_exif_orientation_as_layout_and_measure_read_it(cli, tmp_path):
    stored = np.full((64, 96, 3), 40, np.uint8)
    stored[:16, :16] = 250  # the stored top-left: the top-right once turned 90 deg clockwise
    photo = _with_orientation(tmp_path / "photo.jpg", stored, 6)
    upright = cv2.imread(str(photo), cv2.IMREAD_COLOR)  # how layout and measure read it
    assert upright.shape == (96, 64, 3)
    out = tmp_path / "out.png"
    args = ("convert", photo, "-o", out, "--from", "perspective", "--to", "perspective", "--size", "64x96")
    code, _, err = cli(*args)  # the same 90-degree camera, as shown: the identity
    assert code == 0 and err == "", err
    got = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert got.shape == upright.shape and np.abs(got.astype(int) - upright).max() <= 1
    assert got[:16, -16:].min() > 200 and got[:16, :16].max() < 80


def test_a_panorama_is_the_way_up_its_exif_orientation_shows_it(cli, tmp_path):
    pano = pano_image(64)  # 128x64
    turned = _with_orientation(tmp_path / "turned.jpg", np.rot90(pano, 1), 6)  # stored 64x128, shown 2:1
    code, _, err = cli("convert", turned, "-o", tmp_path / "fish.png", "--size", "64")
    assert code == 0 and err == "", err  # was "an equirectangular image must be 2:1, got 64x128"
    # stored 2:1 but shown 1:2: not a panorama as every viewer shows it; the message says why
    sideways = _with_orientation(tmp_path / "sideways.jpg", pano, 8)
    code, out, err = cli("convert", sideways, "-o", tmp_path / "fish.png", "--size", "64")
    words = ("sideways.jpg", "must be 2:1, got 64x128", "EXIF orientation 8", "stored 128x64")
    assert code == 2 and out == "" and err.count("\n") == 1 and all(w in err for w in words), err


def test_a_16_bit_result_written_as_jpeg_is_scaled_not_saturated(cli, tmp_path):
    """OpenCV's JPEG writer saturates uint16 to 255 (a mean of 255 where 158 was meant); now x/257, said."""
    pano = tmp_path / "pano16.png"
    cv2.imwrite(str(pano), pano_image().astype(np.uint16) * 257)  # 8-bit levels scaled to 16 bits
    out = tmp_path / "view.jpg"
    code, _, err = cli("convert", pano, "--to", "perspective", "--size", "64x48", "-o", out)
    assert code == 0 and "holds 8 bits a channel; the 16-bit result is scaled to 8 bits" in err, err
    written = cv2.imread(str(out))
    reference = tmp_path / "view.png"
    assert cli("convert", pano, "--to", "perspective", "--size", "64x48", "-o", reference)[0] == 0
    expected = cv2.imread(str(reference), cv2.IMREAD_UNCHANGED) / 257.0
    assert written.max() < 255 and abs(float(written.mean()) - float(expected.mean())) < 2.0  # JPEG's loss
    labels = tmp_path / "labels16.png"
    cv2.imwrite(str(labels), np.full((128, 256), 300, np.uint16))
    code, _, err = cli("convert", labels, "--mask", "--to", "perspective", "--size", "64x48", "-o", out)
    assert code == 2 and "16-bit mask's label ids cannot be scaled" in err
