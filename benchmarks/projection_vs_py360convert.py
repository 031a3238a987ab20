"""camrange.omni.project against py360convert: equirect 4096x2048 -> perspective and cube map.

Run: .venv/bin/python benchmarks/projection_vs_py360convert.py [--repeats N] [--image PATH]

Both libraries get the same panorama (the LayoutMP3D example of shared/data,
upscaled bicubically to 4096x2048, or a synthetic one when shared/data is absent),
the same bilinear interpolation and the same mapping: py360convert's
``e2p(img, fov_deg, u_deg, v_deg, out_hw, in_rot_deg)`` is camrange's
``from_equirect(img, camera, yaw_deg=u_deg, pitch_deg=-v_deg, roll_deg=in_rot_deg)``
with a camera whose field of view is measured between the outer pixel centres
(py360convert's convention: fx = (w - 1) / (2 tan(fov / 2))), and its cube faces
are camrange's with ``face_fov_deg = 2 atan(w / (w - 1))``. Reported: median
wall time of the first call (maps built, caches cleared) and of cached calls
(the two libraries' calls alternate, so both see the same machine load), the
speed ratio, and the mean absolute grey-level difference over all channels.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

from camrange.camera import Equirectangular, Pinhole
from camrange.errors import require
from camrange.omni import cube, project

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "pano" / "layoutmp3d_example" / "example.jpg"


def load_pano(path: Path | None) -> tuple[np.ndarray, str]:
    path = path or DATA
    img = cv2.imread(str(path), cv2.IMREAD_COLOR) if path.exists() else None
    if img is None:
        rng = np.random.default_rng(0)
        small = rng.integers(0, 256, (64, 128, 3), dtype=np.uint8)
        return cv2.resize(small, (4096, 2048), interpolation=cv2.INTER_CUBIC), "synthetic (smoothed noise)"
    return cv2.resize(img, (4096, 2048), interpolation=cv2.INTER_CUBIC), f"{path.name} upscaled to 4096x2048"


def interleaved(theirs, ours, repeats: int, before=None) -> tuple[float, float, float, float]:
    """Median wall and CPU seconds of each (theirs_wall, ours_wall, theirs_cpu, ours_cpu).

    The calls alternate so that both libraries see the same machine load; CPU time
    (all threads of the process) measures the work regardless of that load.
    """
    wall: tuple[list[float], list[float]] = ([], [])
    cpu: tuple[list[float], list[float]] = ([], [])
    for _ in range(repeats):
        for i, fn in enumerate((theirs, ours)):
            if before is not None:
                before()
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[i].append(time.perf_counter() - t0)
            cpu[i].append(time.process_time() - c0)
    med = statistics.median
    return med(wall[0]), med(wall[1]), med(cpu[0]), med(cpu[1])


def remap_floor(pano: np.ndarray, face_w: int, face_fov: float, repeats: int) -> float:
    """Median seconds of only the resampling of an e2c: six cv2.remap calls, two threads.

    The maps are camrange's cached fixed-point maps and the outputs are allocated
    once, so nothing but OpenCV's bilinear gather is timed: no map building, no
    output allocation, no dice assembly. Each face is split into two halves so
    both threads stay busy.
    """
    from concurrent.futures import ThreadPoolExecutor

    h, w = pano.shape[:2]
    src = Equirectangular(w, h)
    camera = cube.cube_face_camera(face_w, face_fov)
    rotations = [np.rint(project.view_rotation(y, p)) for y, p in cube.CUBE_FACE_ANGLES_DEG.values()]
    maps = [project.sampling_maps(src, camera, r) for r in rotations]
    faces = [np.empty((face_w, face_w, pano.shape[2]), pano.dtype) for _ in maps]
    half = face_w // 2
    tasks = [(k, r0, r1) for k in range(len(maps)) for r0, r1 in ((0, half), (half, face_w))]

    def run(task: tuple[int, int, int]) -> None:
        k, r0, r1 = task
        m = maps[k]
        assert m.map2 is not None
        cv2.remap(
            pano,
            m.map1[r0:r1],
            m.map2[r0:r1],
            cv2.INTER_LINEAR,
            dst=faces[k][r0:r1],
            borderMode=m.border_mode,
        )

    times = []
    with ThreadPoolExecutor(2) as pool:
        for _ in range(repeats + 1):
            t0 = time.perf_counter()
            list(pool.map(run, tasks))
            times.append(time.perf_counter() - t0)
    return statistics.median(times[1:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--image", type=Path, default=None)
    parser.add_argument("--threads", type=int, default=None, help="cv2.setNumThreads (both libraries)")
    args = parser.parse_args()
    if args.threads is not None:
        cv2.setNumThreads(args.threads)
    p3 = require("py360convert", "bench", "the projection benchmark")
    from py360convert import utils as p3_utils

    pano, what = load_pano(args.image)
    print(
        f"panorama: {what}, {pano.shape[1]}x{pano.shape[0]}x{pano.shape[2]} uint8; bilinear; "
        f"cv2 threads {cv2.getNumThreads()}; py360convert {p3.__version__}"
    )

    def clear_p3() -> None:
        p3_utils.EquirecSampler.from_perspective.cache_clear()
        p3_utils.EquirecSampler.from_cubemap.cache_clear()
        p3_utils.xyzcube.cache_clear()

    out_w = face_w = 1024
    fov_deg, u_deg, v_deg, rot_deg = 90.0, 30.0, 20.0, 0.0
    fx = (out_w - 1) / 2.0 / math.tan(math.radians(fov_deg) / 2.0)
    view = Pinhole(fx, fx, (out_w - 1) / 2.0, (out_w - 1) / 2.0, out_w, out_w)
    face_fov = 2.0 * math.degrees(math.atan(face_w / (face_w - 1.0)))

    cases = {
        "e2p 1024x1024": (
            lambda: p3.e2p(pano, fov_deg, u_deg, v_deg, (out_w, out_w), rot_deg, mode="bilinear"),
            lambda: project.from_equirect(pano, view, u_deg, -v_deg, rot_deg, interpolation="bilinear"),
        ),
        "e2c dice, face 1024": (
            lambda: p3.e2c(pano, face_w, mode="bilinear", cube_format="dice"),
            lambda: cube.equirect_to_cube(pano, face_w, "dice", face_fov_deg=face_fov),
        ),
    }
    print(f"{'case':22s} {'lib':12s} {'first ms':>9s} {'cached ms':>10s} {'cached cpu ms':>14s}")
    for name, (theirs, ours) in cases.items():

        def clear_both() -> None:
            clear_p3()
            project.clear_maps_cache()

        first_p3, first_cr, _, _ = interleaved(theirs, ours, 3, before=clear_both)
        ref, out = theirs(), ours()  # caches warm
        cached_p3, cached_cr, cpu_p3, cpu_cr = interleaved(theirs, ours, args.repeats)
        mad = float(np.abs(out.astype(np.float64) - ref.astype(np.float64)).mean())
        rows = {"py360convert": (first_p3, cached_p3, cpu_p3), "camrange": (first_cr, cached_cr, cpu_cr)}
        for lib, row in rows.items():
            print(f"{name:22s} {lib:12s} {row[0] * 1e3:9.1f} {row[1] * 1e3:10.1f} {row[2] * 1e3:14.1f}")
        print(
            f"{name:22s} speed ratio cached {cached_p3 / cached_cr:5.1f}x (target >= 5; CPU time "
            f"{cpu_p3 / cpu_cr:.1f}x), first call {first_p3 / first_cr:4.1f}x; "
            f"mean |diff| {mad:.4f} grey levels (target <= 1)"
        )
    floor_s = remap_floor(pano, face_w, face_fov, args.repeats)
    print(
        f"e2c floor: the six cv2.remap calls alone (cached maps, preallocated faces, 2 threads) "
        f"{floor_s * 1e3:.1f} ms = {cached_p3 / floor_s:.1f}x py360convert's cached e2c: "
        "the most any cv2.remap-based e2c can reach on this machine"
    )
    exact = cube.equirect_to_cube(pano, face_w, "dice")  # camrange's own faces: 90 deg between edges
    ref = p3.e2c(pano, face_w, mode="bilinear", cube_format="dice")
    mad_exact = float(np.abs(exact.astype(np.float64) - ref).mean())
    print(
        f"e2c with camrange's exact-tiling faces (face_fov_deg=90): mean |diff| "
        f"{mad_exact:.4f} grey levels (faces 1/{face_w} smaller than py360convert's)"
    )
    print(f"load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
