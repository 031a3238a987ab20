"""Output videos: H.264 through PyAV with each frame's time, or OpenCV's mp4v."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from camrange.camera import Camera, Pinhole, Pose, save_camera
from camrange.measure.run import VideoOut
from tests.conftest import FIXTURES  # vfr.mkv: 8 frames at uneven times


def _read(path: Path) -> tuple[str, list[float], list[np.ndarray]]:
    cap = cv2.VideoCapture(str(path))
    fourcc = int(cap.get(cv2.CAP_PROP_FOURCC))
    times, frames = [], []
    while True:
        ok, image = cap.read()
        if not ok:
            break
        times.append(cap.get(cv2.CAP_PROP_POS_MSEC) / 1000.0)
        frames.append(image)
    return "".join(chr((fourcc >> (8 * k)) & 0xFF) for k in range(4)), times, frames


def _frames(n: int, w: int, h: int) -> list[np.ndarray]:
    return [np.full((h, w, 3), (40 * i) % 255, np.uint8) for i in range(n)]


def test_pyav_writes_h264_at_each_frames_time_and_pads_odd_sides(tmp_path):
    pytest.importorskip("av", reason="PyAV (camrange[video]) not installed")
    out = VideoOut(tmp_path / "v.mp4", 30.0)
    assert out.encoder == "pyav"
    times = [0.0, 0.1, 0.15, 0.4, 1.0]
    for image, t in zip(_frames(5, 65, 47), times, strict=True):  # odd: yuv420p needs even sides
        out.write(image, t)
    out.close()
    codec, got, frames = _read(tmp_path / "v.mp4")
    assert codec in ("h264", "avc1") and got == pytest.approx(times, abs=1e-3)
    assert frames[0].shape == (48, 66, 3)  # the last row and column repeated
    assert [int(f[:47, :65].mean()) for f in frames] == pytest.approx(
        [0, 40, 80, 120, 160], abs=5
    )  # YUV 4:2:0 round trip


def test_opencv_writes_mp4v_at_the_nominal_rate(tmp_path):
    out = VideoOut(tmp_path / "v.mp4", 10.0, encoder="opencv")
    for i, image in enumerate(_frames(4, 64, 48)):
        out.write(image, 0.37 * i)  # its times are not kept: OpenCV writes a constant rate
    out.close()
    codec, got, frames = _read(tmp_path / "v.mp4")
    assert codec in ("mp4v", "FMP4") and got == pytest.approx([0.0, 0.1, 0.2, 0.3]) and len(frames) == 4
    with pytest.raises(ValueError, match="encoder"):
        VideoOut(tmp_path / "x.mp4", 10.0, encoder="ffmpeg")  # type: ignore[arg-type]


def test_measure_keeps_a_variable_frame_rate_in_its_output_videos(tmp_path, cli):
    pytest.importorskip("av", reason="PyAV (camrange[video]) not installed")
    cam = save_camera(Camera(Pinhole(60.0, 60.0, 31.5, 23.5, 64, 48), Pose(1.5)), tmp_path / "cam.json")
    code, _, err = cli(
        "measure", FIXTURES / "vfr.mkv", "--camera", cam, "--detector", "synth:", "--out", tmp_path
    )
    assert code == 0, err
    for name in ("annotated", "birdseye"):
        codec, got, _ = _read(tmp_path / f"{name}.mp4")
        assert codec in ("h264", "avc1")
        assert got == pytest.approx([0.0, 0.1, 0.15, 0.4, 0.433, 1.0, 1.01, 1.5], abs=1e-3), name
