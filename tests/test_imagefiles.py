"""Decoding users' images: EXIF orientation kept with every channel and bit depth (imdecode_upright),
a file cut short refused (imread)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from camrange.imagefiles import _exif_orientation, imdecode_upright, imread

Image = pytest.importorskip("PIL.Image")  # an EXIF writer that is not OpenCV


def _save(path, array: np.ndarray, orientation: int):
    exif = Image.Exif()
    exif[0x0112] = orientation  # EXIF 2.32 tag 274, Orientation
    Image.fromarray(array).save(path, exif=exif.tobytes())
    return np.fromfile(path, np.uint8)


@pytest.mark.parametrize("orientation", range(1, 9))
@pytest.mark.parametrize("suffix", [".jpg", ".png"])
def test_every_orientation_as_opencvs_own_imread_color_turns_it(tmp_path, orientation, suffix):
    rgb = np.zeros((30, 50, 3), np.uint8)  # no symmetry: each of the eight turns differs
    rgb[:10, :20], rgb[20:, 30:], rgb[:5, 45:] = (255, 0, 0), (0, 255, 0), (0, 0, 255)
    path = tmp_path / f"o{orientation}{suffix}"
    data = _save(path, rgb, orientation)
    got, used = imdecode_upright(data)
    assert used == orientation
    assert np.array_equal(got, cv2.imread(str(path), cv2.IMREAD_COLOR))


def test_alpha_and_sixteen_bits_are_kept_and_turned(tmp_path):
    rgba = np.zeros((30, 50, 4), np.uint8)
    rgba[..., 3] = 200
    rgba[:10, :20, 3] = 17
    got, used = imdecode_upright(_save(tmp_path / "a.png", rgba, 6))  # 6: 90 deg clockwise to view
    assert used == 6 and got.shape == (50, 30, 4)
    assert np.array_equal(got[..., 3], np.rot90(rgba[..., 3], -1))
    grey = np.arange(1500, dtype=np.uint16).reshape(30, 50) * 40
    got, used = imdecode_upright(_save(tmp_path / "g.png", grey, 8))  # 8: anticlockwise
    assert used == 8 and got.dtype == np.uint16 and np.array_equal(got, np.rot90(grey, 1))


def test_no_or_a_damaged_exif_block_is_upright_and_no_image_is_none(tmp_path):
    cv2.imwrite(str(tmp_path / "plain.png"), np.full((4, 6), 9, np.uint8))
    got, used = imdecode_upright(np.fromfile(tmp_path / "plain.png", np.uint8))
    assert used == 1 and got.shape == (4, 6)
    for block in (b"", b"Exif\0\0", b"MM\0*\0\0\0\x08\0\x05\x01\x12", b"II*\0\xff\xff\xff\x7f", b"XX" * 20):
        assert _exif_orientation(block) == 1
    assert _exif_orientation(b"MM\0*\0\0\0\x08\0\x01\x01\x12\0\x03\0\0\0\x01\0\x06\0\0") == 6
    assert imdecode_upright(np.frombuffer(b"not an image", np.uint8)) is None
    assert imdecode_upright(np.zeros(0, np.uint8)) is None


@pytest.mark.parametrize("flags", [cv2.IMREAD_COLOR, cv2.IMREAD_GRAYSCALE, cv2.IMREAD_UNCHANGED])
def test_imread_is_opencvs_for_a_whole_file_and_none_for_a_jpeg_cut_short(tmp_path, flags):
    rgb = np.random.default_rng(0).integers(0, 255, (240, 320, 3), dtype=np.uint8)  # the scan: most bytes
    path = tmp_path / "o6.jpg"
    data = _save(path, rgb, 6).tobytes()  # turned by its EXIF orientation as cv2.imread turns it
    assert np.array_equal(imread(path, flags), cv2.imread(str(path), flags))
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(data[: len(data) // 2])
    assert cv2.imread(str(cut), flags) is not None  # OpenCV's file read: the first rows, then grey
    assert imread(cut, flags) is None  # was that half-grey image
    assert imread(tmp_path / "missing.png", flags) is None and imread(tmp_path, flags) is None


@pytest.mark.parametrize("suffix", [".jpg", ".png"])
def test_opencv_before_4_12_turns_a_jpeg_and_a_png_by_its_exif_block_read_here(tmp_path, monkeypatch, suffix):
    # OpenCV 4.9-4.11 have no cv2.imdecodeWithMetadata: imdecode_upright gave IMREAD_UNCHANGED
    # images as stored and orientation 1 (convert wrote a phone's portrait photo on its side)
    monkeypatch.delattr(cv2, "imdecodeWithMetadata", raising=False)
    rgb = np.zeros((30, 50, 3), np.uint8)
    rgb[:10, :20], rgb[20:, 30:], rgb[:5, 45:] = (255, 0, 0), (0, 255, 0), (0, 0, 255)
    for orientation in range(1, 9):
        path = tmp_path / f"o{orientation}{suffix}"
        data = _save(path, rgb, orientation)
        for flags in (cv2.IMREAD_UNCHANGED, cv2.IMREAD_COLOR):
            got, used = imdecode_upright(data, flags)
            assert used == orientation
            assert np.array_equal(got, cv2.imread(str(path), cv2.IMREAD_COLOR))  # OpenCV's own colour read


def test_opencv_4xs_imdecode_with_metadata_takes_the_flags_by_name(tmp_path, monkeypatch):
    # OpenCV 4.12-4.14's Python signature is imdecodeWithMetadata(buf[, metadata[, flags]]) (5.x's:
    # (buf, flags[, metadata])): flags given second were parsed as metadata, a cv2.error, and every
    # image was None on 4.12-4.14 ("cannot read image" for every photo in convert and layout)
    real = getattr(cv2, "imdecodeWithMetadata", None)
    if real is None:
        pytest.skip(f"OpenCV {cv2.__version__} has no imdecodeWithMetadata (4.12 and later)")

    def four_x(buf, metadata=None, flags=cv2.IMREAD_ANYCOLOR):
        if metadata is not None:  # 4.12.0 (an int there): "Can't parse 'metadata'. Input argument doesn't
            # provide sequence protocol"
            raise cv2.error("imdecodeWithMetadata: Can't parse 'metadata'")
        return real(buf, flags=flags)

    monkeypatch.setattr(cv2, "imdecodeWithMetadata", four_x)
    path = tmp_path / "o6.jpg"
    got, used = imdecode_upright(_save(path, np.zeros((30, 50, 3), np.uint8), 6))
    assert used == 6 and got.shape == (50, 30, 3)
