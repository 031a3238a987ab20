"""``-`` is standard output for a camera file, refused for every other output; stdout by another name.

Every output option (``OUTPUT_PARAMETERS`` of ``tests/test_cli_output_paths.py``)
took ``-`` as a file name: ``camera new ... -o -`` wrote a file named ``-`` in
the working folder, ``measure --out -`` a folder of that name. A camera file is
one JSON document, which a pipe can take (``... -o - | jq``): the seven options
that write one (``camera new``/``from-kitti``/``from-opencv -o``, the four
``calibrate --out``, ``convert --camera-out``) print it on stdout for ``-``, and
what they say of it (``wrote standard output: ...``, the calibration's report)
on stderr. With ``--json`` a camera file on stdout is refused in one line, exit
2, before any work: the document asked for would have gone to stderr, and
``... 2>/dev/null`` lost it. The others write folders, pictures or an ONNX
model, and refuse ``-`` in one line naming the option, exit 2, before any work.

An output that is stdout by another name (``/dev/stdout``, ``/proc/self/fd/1``,
the file ``>`` sent stdout to) had the ``wrote ...`` line after the camera
file on stdout, which no JSON reader takes; the line is now on stderr (and a
picture there is refused: the command's report went into it). Elsewhere the
``wrote ...`` lines stay on stdout, as the README shows them.

The same table checks one more way an output cannot be written: a relative
one when the working folder has been removed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from tests.test_cli_output_paths import WRITING_OPTIONS

CAMERA_NEW = ("camera", "new", "--model", "pinhole", "--size", "64x48", "--fx", "50", "--height-m", "1.5")
SPEC = ("calibrate", "spec", "--sensor-mm", "6.17", "4.55", "--focal-mm", "4.25", "--size", "64x48")
KITTI_P2 = "P2: 721.5377 0 609.5593 44.85728 0 721.5377 172.854 0.2163791 0 0 1 0.002745884\n"

#: The options that write a camera file, which ``-`` prints on stdout.
CAMERA_FILE_OPTIONS = {
    ("camera new", "-o"),
    ("camera from-kitti", "-o"),
    ("camera from-opencv", "-o"),
    ("calibrate markers", "--out"),
    ("calibrate focal", "--out"),
    ("calibrate chessboard", "--out"),
    ("calibrate spec", "--out"),
    ("convert", "--camera-out"),
}


@pytest.fixture
def files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder (where a file named ``-`` would appear) with a panorama, a fisheye and a camera."""
    monkeypatch.chdir(tmp_path)
    cv2.imwrite("pano.png", np.full((64, 128, 3), 90, np.uint8))
    cv2.imwrite("fish.png", np.full((41, 41, 3), 200, np.uint8))
    Path("calib.txt").write_text(KITTI_P2.replace("P2", "P0") + KITTI_P2)
    fs = cv2.FileStorage("left.yml", cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array([[520.0, 0, 319.5], [0, 521.0, 239.5], [0, 0, 1]]))
    fs.release()
    Path("x.cfg").write_text("[net]\n")
    Path("x.weights").write_bytes(b"")
    Path("frames").mkdir()
    for folder in ("kitti/label_2", "kitti/image_2"):
        Path(folder).mkdir(parents=True)
    save_camera(Camera(Pinhole(50.0, 50.0, 31.5, 23.5, 64, 48), Pose(1.5)), "cam.json")
    return tmp_path


#: Each option that cannot go to stdout, with a command that reaches its check, and what it writes.
REFUSED = {
    ("convert", "--output"): (("convert", "pano.png", "-o", "-"), "the picture", "picture.png"),
    ("convert", "--valid-out"): (
        ("convert", "pano.png", "-o", "o.png", "--valid-out", "-"),
        "the picture",
        "picture.png",
    ),
    ("layout", "--picture"): (
        ("layout", "pano.png", "--camera-height-m", "1.6", "--picture", "-"),
        "the picture",
        "picture.png",
    ),
    ("svf", "--picture"): (
        ("svf", "fish.png", "--circle", "20", "20", "20.5", "--picture", "-"),
        "the picture",
        "picture.png",
    ),
    ("svf", "--polar-picture"): (
        ("svf", "fish.png", "--circle", "20", "20", "20.5", "--polar-picture", "-"),
        "the picture",
        "picture.png",
    ),
    ("models convert", "--output"): (
        ("models", "convert", "x.cfg", "x.weights", "-o", "-"),
        "the ONNX file",
        "model.onnx",
    ),
    ("measure", "--out"): (
        ("measure", "pano.png", "--camera", "cam.json", "--detector", "synth:", "--out", "-"),
        None,
        None,
    ),
    ("demo", "--out"): (("demo", "--out", "-"), None, None),
    ("synth street", "--out"): (("synth", "street", "--out", "-"), None, None),
    ("synth corridor", "--out"): (("synth", "corridor", "--out", "-"), None, None),
    ("eval synth", "--report"): (("eval", "synth", "frames", "--report", "-"), None, None),
    ("eval kitti", "--report"): (
        ("eval", "kitti", "kitti", "--report", "-"),
        None,
        None,
    ),
}


def test_every_output_option_is_either_a_camera_file_or_refuses_a_dash():
    assert CAMERA_FILE_OPTIONS | set(REFUSED) == WRITING_OPTIONS
    assert not CAMERA_FILE_OPTIONS & set(REFUSED)


@pytest.mark.parametrize("option", sorted(REFUSED), ids=" ".join)
def test_a_dash_is_refused_in_one_line_where_no_file_can_go_to_stdout(cli, files, option):
    args, what, example = REFUSED[option]
    code, out, err = cli(*args)
    flag = option[1]  # -o is said by its long form, --output
    if what is None:
        said = f"{flag} -: an output folder cannot be standard output; give a folder name"
    else:
        said = f"{flag} -: {what} cannot go to standard output; give a file name (e.g. {example})"
    assert (code, out, err) == (
        2,
        "",
        f"camrange: error: {said}\n",
    )  # was a file or folder named '-' (or a traceback)
    assert not (files / "-").exists()


def _one_camera(out: str) -> dict:
    """The one JSON document that is all of *out*: a camera file."""
    doc = json.loads(out)  # raises on anything after it
    assert doc["format"] == "camrange-camera/1", doc
    return doc


@pytest.mark.parametrize(
    "args",
    [
        CAMERA_NEW,
        ("camera", "from-kitti", "calib.txt", "--size", "1242x375", "--height-m", "1.65"),
        ("camera", "from-opencv", "left.yml", "--height-m", "1.2"),
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_a_camera_command_prints_the_camera_file_for_a_dash_and_says_so_on_stderr(cli, files, args):
    code, plain, _ = cli(*args)  # no -o: the camera file on stdout
    assert code == 0
    code, out, _ = cli(*args, "--json")  # no -o: the --json document alone on stdout
    assert code == 0 and json.loads(out)["path"] is None
    code, out, err = cli(*args, "-o", "-")
    assert code == 0, err
    assert out == plain and _one_camera(out)  # was "wrote -: ..." and a file named '-'
    assert "wrote standard output: pinhole" in err and not (files / "-").exists()  # was "wrote -: ..."
    code, out, err = cli(*args, "-o", "-", "--json")
    assert (code, out) == (2, ""), err  # was 0, the camera file on stdout and the --json document on stderr


def test_a_camera_file_written_to_a_file_is_still_said_on_stdout(cli, files):
    code, out, err = cli(*CAMERA_NEW, "-o", "cam.json")
    assert code == 0 and err == "" and out.startswith("wrote cam.json: pinhole 64x48"), (out, err)
    code, out, err = cli(*SPEC, "--height-m", "1.5", "--out", "spec.json")
    assert code == 0 and err == "" and out.splitlines()[-1] == "wrote spec.json", (out, err)


def test_kitti_json_is_one_document_on_stdout(cli, files):
    args = ("camera", "from-kitti", "calib.txt", "--size", "1242x375", "--height-m", "1.65")
    code, out, err = cli(*args, "-o", "k.json", "--json")
    assert code == 0, err
    assert json.loads(out)["path"] == "k.json"  # the camera centre's line followed it on stdout
    assert err.startswith("P2 camera centre in the camera-0 frame: ")
    code, out, _ = cli(*args, "-o", "k.json")
    assert code == 0 and "camera centre" in out  # without --json, on stdout as before


def test_a_calibration_prints_the_camera_file_for_a_dash_and_its_report_on_stderr(cli, files):
    args = (*SPEC, "--height-m", "1.5")
    code, report, _ = cli(*args)
    assert code == 0
    code, out, err = cli(*args, "--out", "-")
    assert code == 0, err
    assert _one_camera(out)["pose"]["height_m"] == 1.5 and not (files / "-").exists()
    assert err == report + "wrote standard output\n"  # was "wrote -"
    code, out, err = cli(*args, "--json", "--out", "-")
    assert (code, out) == (2, ""), err  # was 0, the --json document on stderr


def test_convert_prints_the_views_camera_file_for_a_dash(cli, files):
    args = ("convert", "pano.png", "--to", "perspective", "--size", "32", "-o", "o.png", "--height-m", "1.5")
    code, _, err = cli(*args, "--camera-out", "view.json")
    assert code == 0, err
    code, out, err = cli(*args, "--camera-out", "-")
    assert (code, err) == (0, ""), err
    assert _one_camera(out) == json.loads(Path("view.json").read_text())
    assert not (files / "-").exists()
    code, out, err = cli(*args, "--camera-out", "-", "--json")
    assert (code, out) == (2, ""), err  # was 0, the --json summary on stderr


# --json with a camera file on stdout: refused, since both would write it (sweep 15)

CAMERA_INSTEAD = (
    "leave out --json (the camera file is printed) or --out (the --json document holds the camera)"
)
CALIBRATE_INSTEAD = "leave out --json (the camera file is printed, the report goes to stderr)"

#: Each camera-file option, with a command that reaches its check and the end of its message. The
#: inputs that do not exist (missing.*) show that nothing is read before the refusal.
JSON_REFUSED = {
    ("camera new", "-o"): (CAMERA_NEW, "--out", CAMERA_INSTEAD),
    ("camera from-kitti", "-o"): (
        ("camera", "from-kitti", "missing.txt", "--size", "1242x375", "--height-m", "1.65"),
        "--out",
        CAMERA_INSTEAD,
    ),
    ("camera from-opencv", "-o"): (
        ("camera", "from-opencv", "missing.yml", "--height-m", "1.2"),
        "--out",
        CAMERA_INSTEAD,
    ),
    ("calibrate markers", "--out"): (
        ("calibrate", "markers", "--vertical", "missing.csv", "--size", "64x48", "--height-m", "1.5"),
        "--out",
        CALIBRATE_INSTEAD,
    ),
    ("calibrate focal", "--out"): (
        (
            "calibrate",
            "focal",
            "missing.csv",
            "--object-height-m",
            "1.7",
            "--size",
            "64x48",
            "--height-m",
            "1.5",
        ),
        "--out",
        CALIBRATE_INSTEAD,
    ),
    ("calibrate chessboard", "--out"): (
        ("calibrate", "chessboard", "missing", "--height-m", "1.5"),
        "--out",
        CALIBRATE_INSTEAD,
    ),
    ("calibrate spec", "--out"): ((*SPEC, "--height-m", "1.5"), "--out", CALIBRATE_INSTEAD),
    ("convert", "--camera-out"): (
        ("convert", "pano.png", "--to", "perspective", "--size", "32", "-o", "o.png", "--height-m", "1.5"),
        "--camera-out",
        "leave out --json (the camera file is printed)",
    ),
}


def test_every_camera_file_option_refuses_json_with_stdout():
    assert set(JSON_REFUSED) == CAMERA_FILE_OPTIONS


@pytest.mark.parametrize("option", sorted(JSON_REFUSED), ids=" ".join)
def test_a_camera_file_on_stdout_with_json_is_refused_in_one_line_before_any_work(cli, files, option):
    args, flag, instead = JSON_REFUSED[option]
    code, out, err = cli(*args, option[1], "-", "--json")
    assert (code, out) == (2, "")  # was 0: the camera file on stdout, the --json document on stderr
    assert err == (
        f"camrange: error: {flag} - and --json would both write standard output; give {flag} FILE, "
        f"or {instead}\n"
    )
    assert not (files / "-").exists() and not (files / "o.png").exists()  # convert: no picture written


def test_json_with_a_camera_file_to_a_file_still_prints_the_document(cli, files):
    code, out, err = cli(*CAMERA_NEW, "-o", "cam2.json", "--json")
    assert (code, err) == (0, "") and json.loads(out)["path"] == "cam2.json"
    code, out, err = cli(*SPEC, "--height-m", "1.5", "--out", "spec.json", "--json")
    assert (code, err) == (0, "") and json.loads(out)["camera_file"] == "spec.json"


def test_convert_refuses_a_camera_out_folder_before_the_conversion(cli, files):
    Path("d").mkdir()
    args = ("convert", "pano.png", "--to", "perspective", "--size", "32", "-o", "o.png", "--height-m", "1.5")
    code, out, err = cli(*args, "--camera-out", "d")
    assert (code, out) == (2, "")
    assert (
        err
        == "camrange: error: --camera-out d: is a folder; give the camera file to write (e.g. d/view.json)\n"
    )
    assert not Path("o.png").exists()  # was "d: Is a directory" after o.png was written


# stdout by another name: a subprocess, whose stdout is a pipe or a file (CliRunner's is neither)


def _camrange(*args: str, stdout=subprocess.PIPE, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run(
        [sys.executable, "-m", "camrange", *args],
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=cwd,
        timeout=120,
    )


@pytest.mark.skipif(not Path("/dev/stdout").exists(), reason="no /dev/stdout")
@pytest.mark.parametrize("name", ["/dev/stdout", "/proc/self/fd/1"])
def test_a_camera_file_to_stdout_by_another_name_is_said_on_stderr(tmp_path, name):
    if not Path(name).exists():
        pytest.skip(f"no {name}")
    run = _camrange(*CAMERA_NEW, "-o", name, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert _one_camera(run.stdout)  # was followed by "wrote /dev/stdout: ..." on stdout
    assert run.stderr.startswith(f"wrote {name}: pinhole 64x48")
    run = _camrange(*SPEC, "--height-m", "1.5", "--out", name, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert _one_camera(run.stdout) and run.stderr.endswith(f"\nwrote {name}\n")
    run = _camrange(*SPEC, "--height-m", "1.5", "--json", "--out", name, cwd=tmp_path)
    assert (run.returncode, run.stdout) == (2, "")  # was 0, the --json document on stderr
    assert run.stderr == (
        f"camrange: error: --out {name} and --json would both write standard output; give --out FILE, "
        "or leave out --json (the camera file is printed, the report goes to stderr)\n"
    )


def test_a_camera_file_that_stdout_is_redirected_to_is_not_overwritten_by_the_line(tmp_path):
    camera = tmp_path / "cam.json"
    with camera.open("w") as stdout:
        run = _camrange(*CAMERA_NEW, "-o", str(camera), stdout=stdout, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert _one_camera(camera.read_text())  # the "wrote" line went over its first bytes
    assert run.stderr.startswith(f"wrote {camera}: ")


def test_a_picture_that_stdout_is_redirected_to_is_refused(tmp_path):
    cv2.imwrite(str(tmp_path / "fish.png"), np.full((41, 41, 3), 200, np.uint8))
    picture = tmp_path / "p.png"
    with picture.open("w") as stdout:
        run = _camrange("svf", "fish.png", "--circle", "20", "20", "20.5", "--picture", str(picture),
                        stdout=stdout, cwd=tmp_path)  # fmt: skip
    assert run.returncode == 2  # was 0: the SVF report written over the picture's first bytes
    assert run.stderr == (
        f"camrange: error: --picture {picture}: is standard output; give a file name (e.g. picture.png)\n"
    )


def test_a_camera_file_to_the_null_device_stays_quiet(tmp_path):
    with open(os.devnull, "w") as stdout:
        run = _camrange(*CAMERA_NEW, "-o", os.devnull, stdout=stdout, cwd=tmp_path)
    assert run.returncode == 0 and run.stderr == ""  # nothing reads it: the line goes there, as before


#: A relative name for each output of :data:`REFUSED`, by its example (None: a folder).
_RELATIVE_NAME = {None: "made", "picture.png": "made.png", "model.onnx": "made.onnx"}


@pytest.mark.parametrize("option", [*sorted(REFUSED), ("camera new", "-o")], ids=" ".join)
def test_a_relative_output_in_a_removed_working_folder_is_refused_naming_the_option(cli, files, option):
    # os.stat(".") still succeeds there: the writers failed late with `made: No such file or
    # directory`, naming no option and no reason
    if option == ("camera new", "-o"):
        args, name = (*CAMERA_NEW, "-o", "-"), "made.json"
    else:
        args, _, example = REFUSED[option]
        name = _RELATIVE_NAME[example]
    given = list(args)
    at = len(given) - 1 - given[::-1].index("-")  # the output's value
    words = len(option[0].split())  # `eval kitti kitti`: the command's name is no path
    paths = [
        i for i, a in enumerate(given) if words <= i != at and ((files / a).exists() or a.endswith(".png"))
    ]
    given = [str(files / a) if i in paths else a for i, a in enumerate(given)]  # the others' own paths
    given[at] = name
    gone = files / "gone"
    gone.mkdir()
    os.chdir(gone)  # the fixture's monkeypatch.chdir puts the working folder back
    gone.rmdir()
    code, _, err = cli(*given)
    flag = {"-o": "--out" if option[0] == "camera new" else "--output"}.get(option[1], option[1])
    assert (code, err) == (
        2,
        f"camrange: error: {flag} {name}: the working folder has been removed; cd to a folder "
        "that exists, or give a full path\n",
    ), err
