"""What camrange needs of OpenCV at its lower bound (``opencv-python-headless>=4.11``, pyproject.toml).

Each call that differs between the versions the bound allows, checked in
/tmp venvs of opencv-python-headless 4.9.0.80, 4.10.0.84, 4.11.0.86, 4.12.0.88,
4.13.0.92, 4.14.0.94 and 5.1.0.95 (tests/test_imagefiles.py holds the EXIF ones):

- ``cv2.utils.logging`` is a module from 4.13 on; 4.11 and 4.12 have
  ``cv2.setLogLevel`` at the top level instead. The CLI's start called the
  first, so every ``camrange`` command was an AttributeError traceback on 4.11-4.12.
- ``cv2.imdecode`` refuses a JPEG cut short from 4.11 on; 4.9 and 4.10 decode
  it as far as it goes (the rest grey), which camrange then measured: the
  lower bound (was 4.9).
"""

from __future__ import annotations

import cv2
import pytest


def test_the_cli_silences_opencvs_log_without_cv2_utils_logging(monkeypatch):
    from camrange import cli

    levels: list[int] = []
    monkeypatch.delenv("OPENCV_LOG_LEVEL", raising=False)
    monkeypatch.delattr(cv2.utils, "logging", raising=False)  # as OpenCV 4.11 and 4.12
    monkeypatch.setattr(cv2, "setLogLevel", levels.append, raising=False)
    cli._quiet_libraries()  # was AttributeError: module 'cv2.utils' has no attribute 'logging'
    assert levels == [0]  # LOG_LEVEL_SILENT


def test_opencv_refuses_a_jpeg_cut_short():
    import numpy as np

    photo = np.random.default_rng(0).integers(0, 255, (240, 320, 3), dtype=np.uint8)
    data = cv2.imencode(".jpg", photo)[1]
    assert cv2.imdecode(data, cv2.IMREAD_COLOR) is not None
    if cv2.imdecode(data[: data.size // 2], cv2.IMREAD_COLOR) is not None:
        pytest.fail(f"OpenCV {cv2.__version__} decodes half a JPEG: camrange needs 4.11 or later")
