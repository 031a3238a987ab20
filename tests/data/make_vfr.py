"""Write the variable-frame-rate fixtures ``vfr.mkv`` (MJPEG) and ``vfr.mp4`` (H.264).

Eight 64x48 frames at 0, 100, 150, 400, 433, 1000, 1010 and 1500 ms. OpenCV's
writer makes constant-rate files only, so these come from PyAV (not a
dependency of camrange): ``pip install av && python tests/data/make_vfr.py``.
The MKV has no frame index, so OpenCV estimates its frame count from its
duration and nominal rate (46); the MP4's index gives 8.
"""

from fractions import Fraction
from pathlib import Path

import av
import numpy as np

TIMES_MS = [0, 100, 150, 400, 433, 1000, 1010, 1500]

for name, codec, pix_fmt in (("vfr.mkv", "mjpeg", "yuvj420p"), ("vfr.mp4", "libx264", "yuv420p")):
    out = av.open(str(Path(__file__).with_name(name)), "w")
    stream = out.add_stream(codec, rate=30)
    stream.width, stream.height, stream.pix_fmt = 64, 48, pix_fmt
    stream.codec_context.time_base = stream.time_base = Fraction(1, 1000)
    for i, t in enumerate(TIMES_MS):
        frame = av.VideoFrame.from_ndarray(np.full((48, 64, 3), 30 * i % 255, np.uint8), format="rgb24")
        frame = frame.reformat(format=pix_fmt)
        frame.pts, frame.time_base = t, Fraction(1, 1000)
        for packet in stream.encode(frame):
            out.mux(packet)
    for packet in stream.encode():
        out.mux(packet)
    out.close()
