"""``camrange demo``: the whole pipeline on a synthetic street, offline, in seconds.

Renders a street of fences, pillars and people (2-20 m) for the paper's
chest-height camera, detects them by colour keys, estimates distances with the
position, size and fused models (exact camera model, and the paper's FOV-linear
model beside it), prints a table and the MAPE per model within and beyond the
effective range, and writes to ``--out``: ``annotated.png``, ``birdseye.png``,
``results.json`` and the synthetic frame (``scene.*``, format ``camrange-synth/1``).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from camrange.cli._output import dump_json, echo_json, print_tables
from camrange.cli.synth import (
    MAX_PER_FRAME,
    camera_from_spec,
    check_count,
    check_distance_range,
    check_positive,
    check_seed,
)
from camrange.distance.tilt import roll_warning
from camrange.errors import CamrangeError
from camrange.outputs import check_out_folder, working_folder_removed, write_image, writing
from camrange.synth.demo import DEMO_METHODS, DemoRun, run_demo
from camrange.synth.generate import SYNTH_CAMERAS
from camrange.synth.io import save_rendering
from camrange.viz.annotate import annotate
from camrange.viz.birdseye import birdseye

__all__ = ["DEFAULT_OUT", "demo", "open_file", "write_outputs"]

#: Where the demo writes without ``--out`` (in the working folder).
DEFAULT_OUT = "camrange-demo"


def open_file(path: Path) -> str | None:
    """Open *path* in the desktop's viewer; returns a message if there is no display."""
    try:
        if sys.platform == "darwin":
            subprocess.Popen(["open", str(path)])
            return None
        if os.name == "nt":
            os.startfile(str(path))  # type: ignore[attr-defined]
            return None
        if (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and shutil.which("xdg-open"):
            subprocess.Popen(
                ["xdg-open", str(path)],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            return None
    except OSError as exc:
        return f"could not open {path}: {exc}"
    return f"no display found; open {path} yourself"


def write_outputs(run: DemoRun, out: Path) -> dict[str, Path]:
    """Write the annotated image, the bird's-eye map, the frame and ``results.json`` to *out*."""
    out.mkdir(parents=True, exist_ok=True)
    det = run.detections
    fused = run.results["fused"]
    annotated = annotate(run.rendering.image, det.xyxy, list(det.class_name), fused.distance_m, fused.sigma_m)
    truths = run.rendering.objects
    truth_xy = np.full((len(det), 2), np.nan)
    for k, j in enumerate(run.match):
        if j >= 0:
            t = truths[k]
            b = math.radians(t.bearing_deg)
            truth_xy[j] = (t.distance_m * math.sin(b), t.distance_m * math.cos(b))
    bird = birdseye(
        fused.lateral_m,
        fused.forward_m,
        fused.sigma_m,
        list(det.class_name),
        fov_deg=run.camera.field_of_view_deg()[0],
        truth_xy_m=truth_xy,
        effective_range_m=run.effective_range_m,
    )
    paths = {
        "annotated": out / "annotated.png",
        "birdseye": out / "birdseye.png",
        "results": out / "results.json",
    }
    write_image(paths["annotated"], annotated)  # a full disk: OSError naming the file
    write_image(paths["birdseye"], bird)
    paths["scene"] = save_rendering(run.rendering, out, "scene")
    doc = dict(run.document)
    doc["files"] = {k: p.name for k, p in paths.items()}
    with writing(paths["results"]):
        paths["results"].write_text(dump_json(doc) + "\n")
    return paths


def _fmt(value: Any, spec: str = ".2f") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def _range_title(run: DemoRun) -> str:
    """``effective range 2.4-14.6 m (1 px <= 3 %)``, or that there is none (near and far NaN)."""
    near, far = run.effective_range_m
    box_px = run.camera.uncertainty.box_px
    tolerance = f"({box_px:g} px <= {run.document['max_error_pct']:g} %)"
    if not (math.isfinite(near) and near <= far):
        return f"no effective range {tolerance}"
    if math.isinf(far):  # exact box edges (box_px 0): nothing limits it but the horizon
        return f"effective range {near:.1f} m to the horizon (exact box edges)"
    return f"effective range {near:.1f}-{far:.1f} m {tolerance}"


def _print_report(run: DemoRun, paths: dict[str, Path]) -> None:
    from rich.table import Table

    doc = run.document
    table = Table(title=f"camrange demo: seed {doc['seed']}, {_range_title(run)}")
    for col in (
        "#",
        "class",
        "true m",
        "position m",
        "size m",
        "fused m",
        "+- m",
        "fused err %",
        "paper pos. m",
    ):
        table.add_column(col, justify="right" if col not in ("class",) else "left")
    for row in sorted(doc["objects"], key=lambda r: r["true_distance_m"]):
        if not row["detected"]:
            table.add_row(str(row["instance_id"]), row["class_name"], _fmt(row["true_distance_m"]), "missed")
            continue
        err = (row["distance_m"] - row["true_distance_m"]) / row["true_distance_m"] * 100.0
        style = None if row["in_effective_range"] else "dim"
        table.add_row(
            str(row["instance_id"]),
            row["class_name"],
            _fmt(row["true_distance_m"]),
            _fmt(row["distance_position_m"]),
            _fmt(row["distance_size_m"]),
            _fmt(row["distance_m"]),
            _fmt(row["sigma_m"]),
            _fmt(err, "+.1f"),
            _fmt(row["distance_paper_position_m"]),
            style=style,
        )
    summary = Table(title="MAPE % (exact camera model; the paper's FOV-linear model in brackets)")
    for col in ("method", "all", "within range", "beyond range", "n within / beyond"):
        summary.add_column(col, justify="right" if col != "method" else "left")
    for method in DEMO_METHODS:
        s, p = doc["summary"][method], doc["summary_paper_model"][method]
        summary.add_row(
            method,
            f"{_fmt(s['mape_pct'])} [{_fmt(p['mape_pct'])}]",
            f"{_fmt(s['mape_in_range_pct'])} [{_fmt(p['mape_in_range_pct'])}]",
            f"{_fmt(s['mape_beyond_range_pct'])} [{_fmt(p['mape_beyond_range_pct'])}]",
            f"{s['n_in_range']} / {s['n_beyond_range']}",
        )
    console = print_tables(table, summary)  # whole in a pipe or a file, as measure's table
    console.print(
        f"recall {doc['recall']:.0%} ({doc['detections']} detections), "
        f"{doc['timing_s']['total']:.2f} s; wrote {paths['annotated']}, {paths['birdseye']}, "
        f"{paths['results']}",
        soft_wrap=True,  # one line in a pipe or a file, as synth's "wrote" line
    )


def demo(
    out: Annotated[
        Path | None,
        typer.Option("--out", help=f"Output folder (default: {DEFAULT_OUT} in the working folder)."),
    ] = None,
    camera: Annotated[
        str | None, typer.Option("--camera", help=f"Preset ({', '.join(SYNTH_CAMERAS)}) or a camera file.")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scene and the imaging noise.")] = 0,
    objects: Annotated[
        int, typer.Option("--objects", help=f"Objects in the street (1 to {MAX_PER_FRAME}).")
    ] = 10,
    distance_range_m: Annotated[
        tuple[float, float], typer.Option("--distance-range-m", help="True distances LO HI (m).")
    ] = (2.0, 20.0),
    max_error_pct: Annotated[
        float, typer.Option("--max-error-pct", help="1-px error tolerated inside the effective range (%).")
    ] = 3.0,
    open_: Annotated[bool, typer.Option("--open", help="Open the annotated picture.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print results.json instead of tables.")] = False,
) -> None:
    """Run the whole pipeline on a synthetic street and score it (no network, no model)."""
    if out is None:
        if working_folder_removed():  # said as such: the user gave no --out to blame
            raise CamrangeError(
                f"the working folder has been removed (the demo writes to {DEFAULT_OUT} in it); cd to "
                "a folder that exists, or give --out a full path"
            )
        out = Path(DEFAULT_OUT)
    check_out_folder("--out", out)
    check_seed(seed)
    check_count("--objects", objects, 1, MAX_PER_FRAME)  # as synth's counts: 10^6 ran for hours
    check_distance_range("--distance-range-m", distance_range_m)
    check_positive("--max-error-pct", max_error_pct, "percent")
    cam = camera_from_spec(camera, "paper")
    rolled = roll_warning(cam.pose.roll_deg)
    if rolled is not None:
        typer.echo(f"camrange: warning: {rolled}", err=True)
    try:
        run = run_demo(
            cam, seed=seed, objects=objects, distance_range_m=distance_range_m, max_error_pct=max_error_pct
        )
    except ValueError as exc:
        raise CamrangeError(str(exc)) from exc
    paths = write_outputs(run, out)
    if as_json:
        doc = dict(run.document)
        doc["files"] = {k: str(p) for k, p in paths.items()}
        echo_json(doc)
    else:
        _print_report(run, paths)
    if open_:
        message = open_file(paths["annotated"])
        if message:
            typer.echo(message, err=True)
