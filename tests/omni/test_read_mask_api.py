"""``camrange.omni.read_mask``, which the README names as the API of ``svf --mask-kind``, is public."""

from __future__ import annotations

import cv2
import numpy as np

import camrange.omni as omni


def test_read_mask_is_the_api_of_mask_kind(tmp_path):
    assert "read_mask" in omni.__all__ and omni.MASK_KINDS == ("auto", "labels", "binary")
    path = tmp_path / "m.png"
    cv2.imwrite(str(path), np.array([[0, 255], [255, 0]], np.uint8))
    assert omni.read_mask(path)[1] == "binary"  # 0 and 255 only
    cv2.imwrite(str(path), np.array([[0, 1], [3, 4]], np.uint8))
    mask, kind = omni.read_mask(path, mask_kind="labels")
    assert kind == "labels" and mask.tolist() == [[0, 1], [3, 4]]
