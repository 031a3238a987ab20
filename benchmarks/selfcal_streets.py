"""``camrange measure --selfcal`` on rendered streets whose camera file has the wrong pose.

    python benchmarks/selfcal_streets.py [--frames 12] [--seed 5]

Renders streets with ``camrange synth street`` (people, pillars, fences; exact
truth per object) through three cameras, then measures them with
``--detector synth:`` and a camera file that says the camera is level, with
and without self-calibration:

1. the ``pinhole-640`` preset (1.5 m, 3 deg down);
2. the same camera rolled 4 deg;
3. the ``fisheye`` preset (180 deg equidistant, 1.5 m) pitched 5 deg down.

Prints, per setup, the ground-plane model's and the fused distance's mean
relative error against the truth (rows matched to objects by their boxes; over
the estimates there are, the objects without one counted apart) and the range
of the fitted pitch and roll, and how often the fused distance is within one
and two of its sigmas of the truth (68 and 95 % for a calibrated sigma).
Runs through the real CLI in this process; about a minute.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from camrange.camera import save_camera
from camrange.cli import main as cli_main
from camrange.synth.generate import preset_camera

CLASSES = "person,pillar,fence"


def camrange(argv: list[str]) -> int:
    """The CLI in this process, its own stdout (tables, summary lines) kept quiet."""
    with contextlib.redirect_stdout(io.StringIO()):
        return cli_main(argv)


def render(root: Path, camera: str, frames: int, seed: int) -> tuple[Path, Path, dict]:
    """Streets through *camera*: (images folder, truth folder, the frames' camera document)."""
    truth = root / "truth"
    args = ["synth", "street", "--camera", camera, "--frames", str(frames), "--seed", str(seed)]
    if camrange([*args, "--classes", CLASSES, "--out", str(truth)]) != 0:
        raise SystemExit("selfcal_streets: rendering failed")
    images = root / "images"
    images.mkdir()
    for png in truth.glob("street_s*[0-9].png"):  # the pictures, not the label/instance masks
        shutil.copy(png, images)
    return images, truth, json.loads(next(truth.glob("*.json")).read_text())["camera"]


def camera_file(path: Path, doc: dict, pitch_deg: float, roll_deg: float) -> Path:
    doc = json.loads(json.dumps(doc))
    doc["pose"]["pitch_deg"], doc["pose"]["roll_deg"] = pitch_deg, roll_deg
    path.write_text(json.dumps(doc))
    return path


def measure(images: Path, truth: Path, camera: Path, out: Path, extra: list[str]) -> dict[str, object]:
    """Mean relative errors of the ground-plane and fused distances, and the poses used."""
    argv = ["measure", str(images), "--camera", str(camera), "--detector", "synth:", "--out", str(out)]
    if camrange([*argv, *extra]) not in (0, 1):
        raise SystemExit(f"selfcal_streets: measure failed: {extra}")
    errors: dict[str, list[float]] = {"distance_position_m": [], "distance_m": []}
    pitches, rolls, z = [], [], []
    for line in (out / "results.jsonl").read_text().splitlines():
        row = json.loads(line)
        objects = json.loads((truth / (Path(row["source"]).stem + ".json")).read_text())["objects"]
        match = [o for o in objects if np.allclose(o["xyxy"], row["xyxy"], atol=2.0)]
        if len(match) != 1:
            continue
        true_m = match[0]["distance_m"]
        for key, values in errors.items():
            values.append(np.inf if row[key] is None else abs(row[key] - true_m) / true_m)
        if row["distance_m"] is not None and row["sigma_m"] is not None and row["sigma_m"] > 0:
            z.append(abs(row["distance_m"] - true_m) / row["sigma_m"])
        pitches.append(row["pitch_deg"])
        rolls.append(row["roll_deg"])

    def mean_pct(values: list[float]) -> float:  # over the estimates there are
        finite = np.asarray(values)[np.isfinite(values)]
        return 100 * float(finite.mean()) if finite.size else float("nan")

    return {
        "n": len(pitches),
        "position_pct": mean_pct(errors["distance_position_m"]),
        "fused_pct": mean_pct(errors["distance_m"]),
        "misses": int(np.isinf(errors["distance_position_m"]).sum()),
        # the fused sigma's coverage: a calibrated one-sigma holds 68 % within 1 sigma, 95 % within 2
        "within_1_sigma": float(np.mean(np.asarray(z) <= 1.0)) if z else float("nan"),
        "within_2_sigma": float(np.mean(np.asarray(z) <= 2.0)) if z else float("nan"),
        "pitch": (min(pitches), max(pitches)),
        "roll": (min(rolls), max(rolls)),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--seed", type=int, default=5)
    args = parser.parse_args(argv)
    pinhole = preset_camera("pinhole-640")
    fisheye = preset_camera("fisheye")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        rolled = root / "rolled.json"
        save_camera(pinhole.with_pose(pinhole.pose.replace(roll_deg=4.0)), rolled)
        pitched = root / "fisheye5.json"
        save_camera(fisheye.with_pose(fisheye.pose.replace(pitch_deg=5.0)), pitched)
        setups = {
            "pinhole-640, 3 deg down": ("pinhole-640", [(3.0, 0.0, []), (0.0, 0.0, []),
                (0.0, 0.0, ["--selfcal", "pitch"]),
                (0.0, 0.0, ["--selfcal", "pitch", "--selfcal-frames", str(args.frames)]),
                (6.0, 0.0, ["--selfcal", "pitch"]), (0.0, 0.0, ["--selfcal", "pitch_roll"])]),
            "the same, rolled 4 deg": (str(rolled), [(3.0, 4.0, []), (3.0, 0.0, []),
                (0.0, 0.0, ["--selfcal", "pitch"]), (0.0, 4.0, ["--selfcal", "pitch"]),
                (0.0, 0.0, ["--selfcal", "pitch_roll"]),
                (0.0, 0.0, ["--selfcal", "pitch_roll", "--selfcal-frames", str(args.frames)]),
                (0.0, 4.0, ["--selfcal", "pitch_roll"]),
                (0.0, 0.0, ["--selfcal", "pitch_roll", "--selfcal-roll", "camera"])]),
            "fisheye 180 deg, 5 deg down": (str(pitched), [(5.0, 0.0, []), (0.0, 0.0, []),
                (0.0, 0.0, ["--selfcal", "pitch"]), (0.0, 0.0, ["--selfcal", "pitch_roll"])]),
        }  # fmt: skip
        for k, (title, (camera, runs)) in enumerate(setups.items()):
            images, truth, doc = render(root / f"s{k}", camera, args.frames, args.seed)
            print(f"== {title}: {args.frames} streets (seed {args.seed}), camera file's pose, option")
            for j, (pitch, roll, extra) in enumerate(runs):
                file = camera_file(root / f"s{k}" / f"cam{j}.json", doc, pitch, roll)
                r = measure(images, truth, file, root / f"s{k}" / f"out{j}", extra)
                label = f"file: pitch {pitch:g}, roll {roll:g}; {' '.join(extra) or 'no selfcal'}"
                print(
                    f"   {label:<60} ground plane {r['position_pct']:6.1f} %  fused {r['fused_pct']:4.1f} %  "
                    f"(n {r['n']}, {r['misses']} without estimate)  pitch {r['pitch'][0]:.2f}-"
                    f"{r['pitch'][1]:.2f}  roll {r['roll'][0]:.2f}-{r['roll'][1]:.2f} deg  "
                    f"within 1/2 sigma {100 * r['within_1_sigma']:.0f}/{100 * r['within_2_sigma']:.0f} %"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
