"""svf, layout and convert on a file that gives no image, and on a FIFO: one family of lines.

Every command says ``camrange: error: cannot read WHAT PATH: REASON`` (WHAT the
file's role: ``image``, ``mask``, ``panorama``), the reason from
:func:`camrange.imagefiles.why_unreadable`. Before, the same cut JPEG was
``cannot read image F (missing or not an image)`` in svf, ``cannot read
panorama F (missing or not an image)`` in layout and ``cannot read image F (not
an image OpenCV can decode)`` in convert, a missing file ``... (missing or not
an image)`` or ``... F: No such file or directory``, and an empty file the same
as a text file.

A FIFO with a writer (``mkfifo``, or bash's ``camrange layout <(cat pano.jpg)``,
a pipe at ``/dev/fd/N``) was refused by all three (``cv2.imread`` cannot seek
it, ``np.fromfile`` raised "obtaining file position failed"); it is read once,
to its end, as ``cat`` reads it.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange import imagefiles
from camrange.camera import Camera, Equirectangular, Pose
from camrange.synth import Corridor, render
from tests.fed_paths import fed as _fed
from tests.fed_paths import posix_only

#: The reasons of camrange.imagefiles.why_unreadable, by the kind of bad file.
REASONS = {
    "text": "not a decodable image (not in a format OpenCV reads)",
    "cut_jpeg": "not a decodable image (a JPEG file, damaged or cut short)",
    "cut_png": "not a decodable image (a PNG file, damaged or cut short)",
    "empty": "an empty file (0 bytes)",
    "missing": "no such file",
    "folder": "a folder, not an image",
}


#: FIFOs, /dev/fd pipes and /dev/null: the POSIX systems'.


def _bad_file(folder: Path, kind: str) -> Path:
    """A file of *kind* (a key of :data:`REASONS`) in *folder*."""
    photo = np.random.default_rng(0).integers(0, 255, (64, 128, 3), dtype=np.uint8)
    path = folder / f"{kind}.{'png' if kind == 'cut_png' else 'jpg'}"
    if kind == "text":
        path.write_text("width,height\n1,2\n")  # a CSV given for a photo
    elif kind in ("cut_jpeg", "cut_png"):
        data = cv2.imencode(path.suffix, photo)[1].tobytes()
        path.write_bytes(data[: len(data) // 2])  # a download cut short
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "folder":
        path.mkdir()
    return path


#: (arguments, the file's role in the message); FILE is the bad file, PANO a good 2:1 panorama.
COMMANDS = [
    (("svf", "FILE"), "image"),
    (("svf", "--mask", "FILE"), "mask"),
    (("layout", "FILE", "--camera-height-m", "1.6"), "panorama"),
    (("layout", "PANO", "--camera-height-m", "1.6", "--mask", "FILE"), "mask"),
    (("convert", "FILE", "-o", "OUT"), "image"),
]


@pytest.mark.parametrize(
    ("args", "what", "kind"),
    [
        (args, what, kind)
        for args, what in COMMANDS
        for kind in REASONS
        if not (args == ("svf", "FILE") and kind == "folder")  # svf FOLDER measures the photos in it
    ],
)
def test_a_file_that_gives_no_image_is_one_line_of_one_family(cli, tmp_path, args, what, kind):
    bad = _bad_file(tmp_path, kind)
    cv2.imwrite(str(tmp_path / "pano.png"), np.zeros((32, 64, 3), np.uint8))
    names = {"FILE": bad, "PANO": tmp_path / "pano.png", "OUT": tmp_path / "out.png"}
    code, out, err = cli(*(names.get(a, a) for a in args))
    assert code == 2 and out == ""
    assert err == f"camrange: error: cannot read {what} {bad}: {REASONS[kind]}\n"


def test_a_folders_unreadable_photos_are_skipped_each_with_its_reason(cli, tmp_path):
    folder = tmp_path / "photos"
    folder.mkdir()
    cv2.imwrite(str(folder / "a.png"), np.full((64, 64, 3), 200, np.uint8))
    kinds = ("cut_jpeg", "empty", "text")
    for kind in kinds:
        _bad_file(folder, kind)
    code, _, err = cli("svf", folder, "--circle", "31.5", "31.5", "32")
    assert code == 1  # the batch goes on past them
    assert err.splitlines() == [
        *(f"camrange: skipped {folder / f'{k}.jpg'}: cannot read image: {REASONS[k]}" for k in kinds),
        "camrange: 1 image(s) measured, 3 failed",
    ]


@posix_only
def test_why_unreadable_names_a_device_and_the_systems_reason(tmp_path):
    assert imagefiles.why_unreadable("/dev/null") == "not a regular file (a FIFO or a device?)"
    assert imagefiles.why_unreadable(tmp_path / "x.jpg", error=PermissionError(13, "Permission denied")) == (
        "Permission denied"
    )
    with pytest.raises(ValueError, match=r"cannot read mask /dev/null: not a regular file"):
        imagefiles.read_image_file("/dev/null", "mask")  # a CamrangeError, which is a ValueError


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A corridor panorama (the paper's zone 2, 2.0 m wide, 2.7 m high; Table 4) and a fisheye photo."""
    folder = tmp_path_factory.mktemp("fed")
    rend = render(
        Corridor(2.0, 2.7, 20.0), Camera(Equirectangular(1024, 512), Pose(1.6)), position_m=(0.3, 2.0)
    )
    cv2.imwrite(str(folder / "pano.jpg"), rend.image)
    n = 201
    y, x = np.mgrid[:n, :n] - (n - 1) / 2
    photo = np.full((n, n, 3), 40, np.uint8)
    photo[np.hypot(x, y) <= n / 6] = 230  # sky within 30 deg of the zenith (equidistant)
    cv2.imwrite(str(folder / "fish.png"), photo)
    cv2.imwrite(str(folder / "sky.png"), np.where(photo[..., 0] > 100, 255, 0).astype(np.uint8))
    return folder


@posix_only
@pytest.mark.parametrize("how", ["fifo", "pipe"])
@pytest.mark.parametrize(
    "args",
    [
        ("layout", "FED:pano.jpg", "--camera-height-m", "1.6"),
        ("svf", "FED:fish.png", "--circle", "100", "100", "100.5"),
        ("svf", "--mask", "FED:sky.png"),
        ("convert", "FED:pano.jpg", "-o", "OUT", "--to", "perspective", "--size", "64"),
    ],
)
def test_a_fifo_with_a_writer_is_read_once_as_the_file_is(cli, tmp_path, inputs, how, args):
    def run(fed_path_of):
        out_png = tmp_path / f"out-{len(list(tmp_path.iterdir()))}.png"
        names = [fed_path_of(a[4:]) if a.startswith("FED:") else out_png if a == "OUT" else a for a in args]
        code, out, err = cli(*names)
        return code, out, err, (cv2.imread(str(out_png), cv2.IMREAD_UNCHANGED) if "OUT" in args else None)

    code, want, want_err, want_png = run(lambda name: inputs / name)
    assert code == 0, want_err
    (name,) = (a[4:] for a in args if a.startswith("FED:"))
    with _fed(tmp_path, (inputs / name).read_bytes(), how) as fed:
        code, out, err, png = run(lambda _: fed)
    assert code == 0 and err == want_err == "", (
        err
    )  # was "cannot read panorama /dev/fd/63 (missing or not an image)"
    assert out == want
    if want_png is not None:
        assert np.array_equal(png, want_png)


@posix_only
def test_imread_reads_a_fifo_once(tmp_path, inputs):
    with _fed(tmp_path, (inputs / "fish.png").read_bytes(), "fifo") as fed:
        got = imagefiles.imread(fed, cv2.IMREAD_UNCHANGED)  # was None: cv2.imread cannot seek a FIFO
    assert np.array_equal(got, cv2.imread(str(inputs / "fish.png"), cv2.IMREAD_UNCHANGED))
