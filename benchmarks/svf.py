"""Sky view factor: accuracy against closed forms, agreement with hemispheR, and speed.

Run: .venv/bin/python benchmarks/svf.py [--repeats 5]

Prints
- the largest |error| of the cosine and solid-angle SVF against cos^2(beta) / 1 - sin(beta)
  (uniform horizon, beta 0..75 deg) and of the cosine SVF against Oke's canyon cos(atan(2H/W)),
  per lens, on 501 x 501 analytic fisheye masks;
- the largest |difference| of the chestnut gap fractions from hemispheR's table
  (shared/data/fisheye/REFERENCE.md) and the openness;
- median wall times of classify_sky and sky_view_factor on the 2272 x 1704 chestnut photo.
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

from camrange.camera import Fisheye
from camrange.omni.classify import classify_sky
from camrange.omni.lens import ImageCircle, Lens, parse_lens
from camrange.omni.svf import hemisphere_geometry, sky_view_factor

DATA = Path(os.environ.get("CAMRANGE_DATA", Path(__file__).resolve().parents[1].parent / "shared" / "data"))
REFERENCE_GF = np.array(
    [
        [0.03561298, 0.07041801, 0.04254649, 0.12668810, 0.05609833, 0.04019293, 0.06649858, 0.006752412],
        [0.06794124, 0.04197934, 0.20285159, 0.14235998, 0.11460359, 0.12028276, 0.04903867, 0.056008700],
        [0.10305717, 0.06669285, 0.08786911, 0.07853917, 0.05599374, 0.09634138, 0.06792256, 0.106224229],
        [0.08239523, 0.04155401, 0.05836723, 0.10967222, 0.03381894, 0.08813624, 0.11716016, 0.061097671],
        [0.02757889, 0.03303338, 0.03144297, 0.05687816, 0.01977497, 0.06933212, 0.11588438, 0.073508752],
        [0.06891697, 0.01458520, 0.01906895, 0.05737915, 0.08741001, 0.07077830, 0.19257719, 0.036927811],
    ]
)


def closed_forms(n: int = 501) -> None:
    print(f"closed forms, {n} x {n} masks: max |error|")
    print(f"{'lens':>14} {'cos^2(beta)':>12} {'1-sin(beta)':>12} {'Oke canyon':>11}")
    for projection in ("equidistant", "equisolid", "stereographic", "orthographic"):
        cam = Fisheye.from_fov(projection, 180.0, n, n)  # type: ignore[arg-type]
        u, v = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
        d = cam.unproject(np.stack([u, v], axis=-1))
        circle, lens = ImageCircle(cam.cx, cam.cy, n / 2), Lens(projection)  # type: ignore[arg-type]
        geometry = hemisphere_geometry((n, n), circle, lens)
        e_cos = e_sol = e_oke = 0.0
        with np.errstate(invalid="ignore", divide="ignore"):
            for beta in (5.0, 15.0, 30.0, 45.0, 60.0, 75.0):
                b = math.radians(beta)
                r = sky_view_factor(d[..., 2] >= math.sin(b), lens, circle, geometry=geometry)
                e_cos = max(e_cos, abs(r.svf - math.cos(b) ** 2))
                e_sol = max(e_sol, abs(r.svf_by_method["solid-angle"] - (1 - math.sin(b))))
            for h, w in ((0.5, 1.0), (1.0, 1.0), (2.0, 1.0), (3.0, 1.0)):
                sky = (d[..., 2] > 0) & (np.abs(d[..., 1]) * h <= d[..., 2] * w / 2)
                r = sky_view_factor(sky, lens, circle, geometry=geometry)
                e_oke = max(e_oke, abs(r.svf - math.cos(math.atan(2 * h / w))))
        print(f"{projection:>14} {e_cos:12.5f} {e_sol:12.5f} {e_oke:11.5f}")


def chestnut(repeats: int) -> None:
    path = DATA / "fisheye" / "chestnut_coolpix4500_fc-e8.jpg"
    if not path.exists():
        print(f"chestnut: {path} not found, skipped")
        return
    image = cv2.imread(str(path))
    circle = ImageCircle.from_hemispher(1136, 852, 754, image.shape[0])
    lens = parse_lens("fc-e8")
    t_cls, t_svf = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        c = classify_sky(image, circle=circle)
        t1 = time.perf_counter()
        r7 = sky_view_factor(
            c.sky_mask,
            lens,
            circle,
            rings=7,
            ring_max_deg=70.0,
            binning="hemispher",
            azimuth_origin_deg=270.0,
        )
        t_svf.append(time.perf_counter() - t1)
        t_cls.append(t1 - t0)
    r5 = sky_view_factor(c.sky_mask, lens, circle, rings=5, ring_max_deg=75.0, binning="hemispher")
    diff = np.abs(r7.gap_fraction[:6] - REFERENCE_GF)
    print(f"chestnut: Otsu threshold {c.threshold:g} (hemispheR 107)")
    print(f"  gap fractions vs hemispheR: max |diff| {diff.max():.4f}, mean {diff.mean():.4f} (48 cells)")
    print(f"  openness {100 * r5.openness:.2f} % (hemispheR DIFN 6.19 %)")
    print("  SVF " + ", ".join(f"{k} {v:.4f}" for k, v in r5.svf_by_method.items()))
    print(
        f"  median time: classify_sky {statistics.median(t_cls) * 1e3:.0f} ms, "
        f"sky_view_factor {statistics.median(t_svf) * 1e3:.0f} ms ({r7.n_pixels} px in the circle)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    closed_forms()
    chestnut(args.repeats)


if __name__ == "__main__":
    main()
