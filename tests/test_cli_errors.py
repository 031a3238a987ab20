"""The CLI's last line of defence: refused files, a reader that goes away, libraries' own warnings."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import cv2
import numpy as np
import pytest

from camrange.cli import main
from tests.conftest import write_cut_video

CAMERA_NEW = ("camera", "new", "--model", "pinhole", "--size", "640x480", "--horizontal-fov-deg", "60")


def test_an_out_path_under_a_file_is_one_line_and_exit_2(tmp_path, cli):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    code, _, err = cli(*CAMERA_NEW, "--height-m", "1.5", "--out", blocker / "cam.json")
    assert code == 2, err
    assert err.startswith("camrange: error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert "a_file" in err  # names the path the system refused
    for command in (("demo",), ("measure", blocker, "--camera", tmp_path / "cam.json")):
        code, _, err = cli(*command, "--out", blocker)  # refused before any work
        assert code == 2 and err.count("\n") == 1 and "--out" in err and "not a folder" in err, err


def test_a_closed_pipe_on_stdout_ends_quietly(tmp_path, monkeypatch, capfd):
    camera = tmp_path / "cam.json"
    assert main([*CAMERA_NEW, "--height-m", "1.5", "--out", str(camera)]) == 0
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader went away, as `| head` does once it has its lines
    monkeypatch.setattr(sys, "stdout", os.fdopen(write_end, "w"))
    capfd.readouterr()
    with pytest.raises(SystemExit) as stopped:  # click's EPIPE handling: exit 1, no traceback
        main(["camera", "show", str(camera)])
    assert stopped.value.code == 1
    assert "Traceback" not in capfd.readouterr().err


def _run_with_stdout(
    redirect: str, *args: object, stderr: int = subprocess.PIPE
) -> subprocess.CompletedProcess[str]:
    """``camrange ARGS`` in a real process whose stdout the shell sets up (``>&-`` closes it).

    *stderr* is a pipe read into the result, or a descriptor (a terminal) written to.
    """
    command = " ".join(["exec", '"$@"', redirect])
    return subprocess.run(
        ["sh", "-c", command, "sh", sys.executable, "-m", "camrange", *map(str, args)],
        stderr=stderr,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize("out", [None, "-"], ids=["no --out", "--out -"])
def test_a_camera_file_for_a_closed_stdout_is_an_error_not_lost(out):
    # Python has no sys.stdout when fd 1 is closed: click's echo wrote nothing and the
    # command ended with 0, saying `wrote standard output` for --out -
    run = _run_with_stdout(">&-", *CAMERA_NEW, "--height-m", "1.5", *(("--out", out) if out else ()))
    assert run.returncode == 2, run.stderr
    assert run.stderr == "camrange: error: standard output: it is closed\n"


def test_a_closed_stdout_keeps_the_file_written_before_it_is_said(tmp_path):
    camera = tmp_path / "cam.json"
    run = _run_with_stdout(">&-", *CAMERA_NEW, "--height-m", "1.5", "--out", camera)
    assert run.returncode == 2 and run.stderr == "camrange: error: standard output: it is closed\n"
    assert main(["camera", "show", str(camera)]) == 0  # the file was written whole first


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full (Linux's always-full device) here")
@pytest.mark.parametrize("out", [None, "-"], ids=["no --out", "--out -"])
def test_a_full_stdout_is_named_and_nothing_claims_it_was_written(out):
    run = _run_with_stdout(">/dev/full", *CAMERA_NEW, "--height-m", "1.5", *(("--out", out) if out else ()))
    assert run.returncode == 2, run.stderr
    # it said `No space left on device` naming no file (and nothing of `wrote` follows now)
    assert run.stderr == "camrange: error: standard output: No space left on device\n"


def test_measure_out_with_stdout_closed_and_a_terminal_keeps_its_summary(tmp_path):
    # the progress bar drew on rich's default console, stdout: with stderr a terminal (the bar
    # on) and stdout closed, its last redraw failed the run before summary.json was written
    import pty

    camera = tmp_path / "cam.json"
    assert main([*CAMERA_NEW[:5], "64x48", *CAMERA_NEW[6:], "--height-m", "1.5", "--out", str(camera)]) == 0
    frames = tmp_path / "frames"
    frames.mkdir()
    for k in range(2):
        cv2.imwrite(str(frames / f"f{k}.png"), np.full((48, 64, 3), 90, np.uint8))
    out = tmp_path / "out"
    controller, terminal = pty.openpty()
    try:
        args = ["measure", frames, "--camera", camera, "--detector", "synth:", "--out", out]
        run = _run_with_stdout(">&-", *args, stderr=terminal)
    finally:
        os.close(terminal)
        said = b""
        while True:
            try:
                chunk = os.read(controller, 4096)
            except OSError:  # the terminal's other end is closed: all is read
                break
            if not chunk:
                break
            said += chunk
        os.close(controller)
    assert run.returncode == 2
    assert b"standard output: it is closed" in said
    assert json.loads((out / "summary.json").read_text())["n_frames"] == 2  # the results kept, whole


def test_named_stdout_puts_the_stream_back_and_keeps_other_errors():
    from camrange.cli._stdout import named_stdout

    before = sys.stdout
    with pytest.raises(OSError) as raised, named_stdout():
        assert sys.stdout is not before
        raise OSError(28, "No space left on device")  # not from stdout: unchanged
    assert sys.stdout is before and raised.value.filename is None


def test_library_warnings_stay_off_stderr_and_the_cli_names_the_problem(tmp_path):
    # a real process: FFmpeg reads its log level when the first capture opens
    video = write_cut_video(tmp_path / "v.avi", keep_bytes=1000)  # cut inside a frame
    camera = tmp_path / "cam.json"
    assert main([*CAMERA_NEW[:5], "320x240", *CAMERA_NEW[6:], "--height-m", "1.5", "--out", str(camera)]) == 0
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENCV_")}
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "camrange",
            "measure",
            str(video),
            "--camera",
            str(camera),
            "--detector",
            "synth:",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert run.returncode == 1, run.stderr  # frames measured, the cut reported
    lines = run.stderr.splitlines()
    assert lines and all(line.startswith("camrange: ") for line in lines), run.stderr
    assert any("could not be decoded" in line for line in lines)
    assert all(line.count(str(video)) == 1 for line in lines[:-1])  # the file named once
    end = r"camrange: \d+ frame\(s\) measured, 1 failed"  # the batch's end line
    assert re.fullmatch(end, lines[-1]), run.stderr


def test_damaged_images_get_camrange_lines_only_not_libpngs_or_libjpegs(tmp_path):
    """libpng and libjpeg print their own diagnosis to descriptor 2: the CLI keeps it off (a real process)."""
    import cv2
    import numpy as np

    folder = tmp_path / "in"
    folder.mkdir()
    picture = np.random.default_rng(0).integers(0, 255, (240, 320, 3), dtype=np.uint8)
    cv2.imwrite(str(folder / "a_good.png"), picture)
    png = cv2.imencode(".png", picture)[1].tobytes()
    jpeg = cv2.imencode(".jpg", picture)[1].tobytes()
    (folder / "b_cut.png").write_bytes(png[: len(png) // 3])  # "libpng error: Read Error"
    (folder / "c_cut.jpg").write_bytes(jpeg[: len(jpeg) // 2])  # "Premature end of JPEG file"
    (folder / "d_header.png").write_bytes(png[:8] + b"\x00" * 12)  # OpenCV's "[ERROR:...] readHeader"
    camera = tmp_path / "cam.json"
    assert main([*CAMERA_NEW[:5], "320x240", *CAMERA_NEW[6:], "--height-m", "1.5", "--out", str(camera)]) == 0
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENCV_")}
    command = [sys.executable, "-m", "camrange", "measure", str(folder), "--camera", str(camera)]
    run = subprocess.run(
        [*command, "--detector", "synth:"], capture_output=True, text=True, env=env, timeout=120
    )
    assert run.returncode == 1, run.stderr  # one image measured, the others reported
    lines = run.stderr.splitlines()
    assert all(line.startswith("camrange: ") for line in lines), run.stderr
    assert sum("skipped" in line for line in lines) == 3, run.stderr
    # the user can still ask for everything
    env["OPENCV_LOG_LEVEL"] = "INFO"
    run = subprocess.run(
        [*command, "--detector", "synth:"], capture_output=True, text=True, env=env, timeout=120
    )
    assert any(not line.startswith("camrange: ") for line in run.stderr.splitlines()), run.stderr


def test_usage_errors_are_one_line_naming_the_command(cli):
    for args, needle in (
        (("measure", "x.png", "--camera", "c.json", "--stride", "abc"), "'--stride'"),
        (("camera", "new", "--model", "pinhole", "--size", "640x480", "--height-m", "abc"), "'--height-m'"),
        (("bogus",), "No such command 'bogus'"),
    ):
        code, out, err = cli(*args)
        assert code == 2 and needle in err and out == "", (args, err)
        assert err.startswith("camrange: error: ") and len(err.strip().splitlines()) == 1, err
        assert "--help')" in err  # where to look


def test_native_stderr_quiet_silences_descriptor_2_from_any_thread_and_restores_it(capfd):
    import threading

    from camrange import native_stderr

    native_stderr.enable()
    try:
        barrier = threading.Barrier(2)

        def noisy(tag: str) -> None:
            with native_stderr.quiet():
                barrier.wait()  # both threads inside at once
                os.write(2, f"hidden {tag}\n".encode())
                barrier.wait()

        threads = [threading.Thread(target=noisy, args=(t,)) for t in "ab"]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        os.write(2, b"shown after\n")
    finally:
        native_stderr.enable(False)
    with native_stderr.quiet():  # off: the block changes nothing
        os.write(2, b"shown when off\n")
    err = capfd.readouterr().err
    assert "hidden" not in err and "shown after" in err and "shown when off" in err


def _png_claiming(path, width: int, height: int):
    """A real 8x8 PNG whose header claims *width* x *height* (CRC fixed): OpenCV raises, not returns."""
    import struct
    import zlib

    import cv2
    import numpy as np

    data = bytearray(cv2.imencode(".png", np.zeros((8, 8, 3), np.uint8))[1].tobytes())
    ihdr = data.index(b"IHDR")
    data[ihdr + 4 : ihdr + 12] = struct.pack(">II", width, height)
    data[ihdr + 17 : ihdr + 21] = struct.pack(">I", zlib.crc32(bytes(data[ihdr : ihdr + 17])))
    path.write_bytes(bytes(data))
    return path


def test_second_sweep_inputs_are_one_line(cli, tmp_path):
    """Found by a second sweep: each was a traceback (or ran for minutes)."""
    import json

    from camrange.camera import Camera, Pinhole, Pose, camera_to_dict

    huge = _png_claiming(tmp_path / "huge.png", 100_000, 100_000)  # over CV_IO_MAX_IMAGE_PIXELS
    good = camera_to_dict(Camera(Pinhole(300.0, 300.0, 3.5, 3.5, 8, 8), Pose(1.5)))
    camera = tmp_path / "cam.json"
    camera.write_text(json.dumps(good))
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    wide = tmp_path / "wide.json"
    wide.write_text(json.dumps(good | {"intrinsics": good["intrinsics"] | {"width": 2**40}}))
    import cv2
    import numpy as np

    sky = tmp_path / "sky.png"
    cv2.imwrite(str(sky), np.full((41, 41), 255, np.uint8))  # a binary mask, all sky
    calib = tmp_path / "calib.txt"
    calib.write_text("P2: 1 0 0 0 0 1 0 0 0 0 0 0\n")  # its left 3x3 is singular: refused by its P2[2, 2]
    cases = [
        (("measure", huge, "--camera", camera, "--detector", "synth:"), "huge.png", "not a decodable image"),
        (("svf", huge), "huge.png", ""),
        (("convert", huge, "-o", tmp_path / "o.png"), "huge.png", ""),
        (("layout", huge, "--camera-height-m", "1.5"), "huge.png", ""),
        (("range", "--camera", deep), "deep.json", "nested too deeply"),
        (("range", "--camera", wide), "width must be from 1 to 65536 px", ""),
        (
            ("camera", "from-kitti", calib, "--size", "1242x375", "--height-m", "1.65"),
            "P2[2, 2] must be 1",
            "",
        ),
        (("svf", "--mask", sky, "--rings", "10000000"), "rings must be a whole number from 1 to 3600", ""),
        (
            ("svf", "--mask", sky, "--sectors", str(2**63 - 1)),
            "sectors must be a whole number from 1 to 3600",
            "",
        ),
        (  # beyond int64: refused as the flag is read (tests/test_cli_whole_flags.py)
            ("svf", "--mask", sky, "--sectors", str(2**64)),
            "Invalid value for '--sectors': '18446744073709551616' is out of range",
            "",
        ),
    ]
    for args, needle, more in cases:
        code, _, err = cli(*args)
        assert code == 2 and needle in err and more in err, (args, err)
        assert err.startswith("camrange: error: ") and len(err.strip().splitlines()) == 1, (args, err)


def test_numpy_runtime_warnings_stay_off_the_clis_stderr(cli, tmp_path):
    import json

    import cv2
    import numpy as np

    from camrange.camera import Camera, Pinhole, Pose, camera_to_dict

    doc = camera_to_dict(Camera(Pinhole(300.0, 300.0, 159.5, 119.5, 320, 240), Pose(1.5, pitch_deg=3.0)))
    doc["intrinsics"]["k1"] = 1e300  # overflows in the undistortion's Jacobian
    camera = tmp_path / "k1.json"
    camera.write_text(json.dumps(doc))
    image = tmp_path / "a.png"
    cv2.imwrite(str(image), np.full((240, 320, 3), 90, np.uint8))
    code, _, err = cli("measure", image, "--camera", camera, "--detector", "synth:")
    assert "RuntimeWarning" not in err and all(line.startswith("camrange: ") for line in err.splitlines()), (
        err
    )
    assert code in (0, 2)


def test_a_group_without_its_command_shows_its_help_not_an_empty_error(cli):
    code, out, err = cli("camera")
    assert code == 2 and "Usage" in out + err and "from-opencv" in out + err
    assert "camrange: error:" not in err


def test_an_output_onto_an_input_is_refused_before_it_is_destroyed(cli, tmp_path):
    """Each of these overwrote its input in silence (a second sweep)."""
    import cv2
    import numpy as np

    pano = tmp_path / "pano.png"
    cv2.imwrite(str(pano), np.full((64, 128, 3), 90, np.uint8))
    photo = tmp_path / "photo.png"
    cv2.imwrite(str(photo), np.full((41, 41, 3), 200, np.uint8))
    yml = tmp_path / "left.yml"
    fs = cv2.FileStorage(str(yml), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array([[520.0, 0, 319.5], [0, 520.0, 239.5], [0, 0, 1]]))
    fs.release()
    kitti = tmp_path / "calib.txt"
    kitti.write_text("P2: 721.5 0 609.6 44.9 0 721.5 172.9 0.2 0 0 1 0.003\n")
    readings = tmp_path / "v.csv"
    readings.write_text("camera_height_m,blind_area_m\n1.2,2.4\n1.5,3.0\n")
    before = {p: p.read_bytes() for p in (pano, photo, yml, kitti, readings)}
    cases = [
        (("convert", pano, "-o", pano), "--output", "is the input"),
        (
            ("convert", pano, "-o", tmp_path / "o.png", "--valid-out", tmp_path / "o.png"),
            "--valid-out",
            "is also",
        ),
        (("layout", pano, "--camera-height-m", "1.5", "--picture", pano), "--picture", "is the input"),
        (("svf", photo, "--picture", photo), "--picture", "is the input"),
        (("camera", "from-opencv", yml, "--height-m", "1.5", "-o", yml), "--out", "is the input"),
        (
            ("camera", "from-kitti", kitti, "--size", "1242x375", "--height-m", "1.65", "-o", kitti),
            "--out",
            "",
        ),
        (
            ("calibrate", "markers", "--vertical", readings, "--out", readings, "--height-m", "1.2"),
            "--out",
            "is the input",
        ),
    ]
    for args, option, words in cases:
        code, _, err = cli(*args)
        assert code == 2 and option in err and words in err, (args, err)
        assert "destroy" in err or "is also" in err, err
        assert len(err.strip().splitlines()) == 1, err
    assert {p: p.read_bytes() for p in before} == before  # nothing was touched


@pytest.mark.parametrize(
    ("args", "where"),
    [
        (("svf", ""), "after svf"),  # Path("") is ".": the working folder was measured as a batch
        (("measure", "", "--camera", "cam.json"), "after measure"),
        (("calibrate", "chessboard", "", "--board", "9x6", "--square-m", "0.02"), "after chessboard"),
        (("range", "--camera", ""), "after --camera"),
        (("camera", "show", "--json", "--camera="), "--camera"),
    ],
)
def test_an_empty_argument_is_one_line_before_anything_runs(cli, tmp_path, monkeypatch, args, where):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.jpg").write_bytes(b"")  # what a batch over the working folder would have read
    code, out, err = cli(*args)
    assert code == 2 and out == ""
    assert err == (
        f"camrange: error: an empty argument ({where}); an unset shell variable? every value must be given\n"
    )
