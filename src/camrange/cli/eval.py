"""``camrange eval``: measure distance estimates against ground truth.

Commands:

* ``camrange eval table results.csv --truth COL --estimate COL [--range-m LO HI]``
  (also ``camrange eval results.csv ...``: a first argument that is not a
  command name is taken as the table of ``eval table``);
* ``camrange eval kitti DIR... [--method M] [--camera-height-m H] [--target T] [--report DIR]``;
* ``camrange eval synth DIR... [--method M] [--target T] [--report DIR]`` (frames of ``camrange synth``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from typer.core import TyperGroup

from camrange.camera import PoseUncertainty
from camrange.camera.pose import MAX_HEIGHT_M
from camrange.cli._output import echo_json
from camrange.distance import DistanceMethod, Poi, PositionModel, SelfCalRoll
from camrange.distance.tilt import MAX_TILT_DEG
from camrange.errors import CamrangeError, require
from camrange.evaluate.frames import FrameResult, FrameSkipped, ObjectSet, SelfCal, concat_results, summarize
from camrange.evaluate.kitti import (
    KittiSetup,
    KittiTarget,
    check_kitti_calib,
    check_kitti_folder,
    iter_kitti_results,
    kitti_visible_doc,
)
from camrange.evaluate.metrics import DistanceMetrics, binned_metrics, distance_metrics
from camrange.evaluate.table import read_distance_columns
from camrange.outputs import check_out_folder

__all__ = ["app", "in_range_keys", "unique_folders"]

_DEFAULT_SIGMA = PoseUncertainty()


class _DefaultTableGroup(TyperGroup):
    """A group whose first argument, when it is not a command name, goes to ``table``."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        if args and not args[0].startswith("-") and args[0] not in self.commands:
            args = ["table", *args]
        return super().parse_args(ctx, args)


app = typer.Typer(
    cls=_DefaultTableGroup,
    help=(
        "Measure distance estimates against ground truth (results tables, KITTI). "
        "`camrange eval results.csv ...` is short for `camrange eval table results.csv ...`."
    ),
    no_args_is_help=True,
)


def in_range_keys(metrics: DistanceMetrics) -> dict[str, Any]:
    """The metrics with ``_in_range`` before the unit suffix: ``mape_in_range_pct``, ``recall_in_range``."""
    out: dict[str, Any] = {}
    for key, value in metrics.to_dict().items():
        for unit in ("_pct", "_m"):
            if key.endswith(unit):
                out[f"{key[: -len(unit)]}_in_range{unit}"] = value
                break
        else:
            out[f"{key}_in_range"] = value
    return out


def unique_folders(dirs: Iterable[Path]) -> list[Path]:
    """*dirs* without repeats (compared resolved: ``D``, ``D/.`` and a link to ``D`` are one), in order.

    Each repeat is said on stderr (``camrange: warning: D/. is the same folder as D; evaluated
    once``): its frames would otherwise count twice in every figure.
    """
    seen: dict[Path, Path] = {}
    for d in dirs:
        first = seen.get(d.resolve())
        if first is None:
            seen[d.resolve()] = d
            continue
        again = "given twice" if str(first) == str(d) else f"is the same folder as {first}"
        typer.echo(f"camrange: warning: {d} {again}; evaluated once", err=True)
    return list(seen.values())


def _fmt(value: float, digits: int = 4) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}f}"


# options shared by the kitti and synth commands (one definition, one help text)
SelfcalOpt = Annotated[
    SelfCal, typer.Option("--selfcal", help="Fit pitch (and roll, height) per frame to its boxes.")
]
SelfcalRollOpt = Annotated[
    SelfCalRoll,
    typer.Option(
        "--selfcal-roll",
        help="What a fitted roll is: the ground's sideways tilt, or the camera's own (it turns the boxes).",
    ),
]
TargetOpt = Annotated[
    KittiTarget, typer.Option("--target", help="True distance to the footprint: nearest point or centre.")
]
PositionModelOpt = Annotated[
    PositionModel, typer.Option("--position-model", help="Ground-plane model: exact or paper (FOV-linear).")
]
PoiOpt = Annotated[Poi, typer.Option("--poi", help="Point of interest of the box.")]
ReportOpt = Annotated[
    Path | None, typer.Option("--report", help="Write report.md, objects.csv and plots here.")
]


@app.command("table")
def table(
    path: Annotated[Path, typer.Argument(help="Results CSV, one row per object, with a header.")],
    truth: Annotated[str, typer.Option("--truth", help="Column of the true distance (m).")],
    estimate: Annotated[
        str, typer.Option("--estimate", help="Column of the estimated distance (m); empty = missed.")
    ],
    range_m: Annotated[
        tuple[float, float] | None,
        typer.Option("--range-m", help="Also report LO <= truth < HI (m), e.g. the effective range 0 10."),
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Metrics of one estimate column against the truth column of a results table."""
    truth_m, estimate_m = read_distance_columns(path, truth, estimate)
    if range_m is not None and not range_m[0] < range_m[1]:
        raise CamrangeError(f"--range-m: expected LO < HI, got {range_m[0]:g} {range_m[1]:g}")
    overall = distance_metrics(truth_m, estimate_m)
    doc: dict[str, Any] = {"path": path, "truth": truth, "estimate": estimate, **overall.to_dict()}
    if range_m is not None:
        doc["range_m"] = list(range_m)
        doc.update(in_range_keys(distance_metrics(truth_m, estimate_m, range_m=range_m)))
    doc["bins"] = {k: v.to_dict() for k, v in binned_metrics(truth_m, estimate_m).items()}
    if json_:
        echo_json(doc)
        return
    typer.echo(f"{path}: {estimate} vs {truth}")
    typer.echo(
        f"  all: {overall.n_detected}/{overall.n_objects} detected, recall {_fmt(overall.recall)}, "
        f"MAPE {_fmt(overall.mape_pct, 2)} %, RMSE {_fmt(overall.rmse_m, 3)} m, delta1 {_fmt(overall.delta1)}"
    )
    if range_m is not None:
        typer.echo(
            f"  {range_m[0]:g}-{range_m[1]:g} m: {doc['n_detected_in_range']}/{doc['n_objects_in_range']} "
            f"detected, recall {_fmt(doc['recall_in_range'])}, MAPE {_fmt(doc['mape_in_range_pct'], 2)} %"
        )


@app.command("kitti")
def kitti(
    dirs: Annotated[
        list[Path], typer.Argument(help="KITTI object or tracking folders (label_2, image_2, calib).")
    ],
    method: Annotated[
        DistanceMethod, typer.Option("--method", help="Headline method (all three are reported).")
    ] = "fused",
    camera_height_m: Annotated[
        float, typer.Option("--camera-height-m", help="Camera height above the road (m).")
    ] = 1.65,
    pitch_deg: Annotated[float, typer.Option("--pitch-deg", help="Camera pitch (deg, + down).")] = 0.0,
    sigma_height_m: Annotated[
        float, typer.Option("--sigma-height-m", help="Height uncertainty (m).")
    ] = _DEFAULT_SIGMA.height_m,
    sigma_pitch_deg: Annotated[
        float, typer.Option("--sigma-pitch-deg", help="Pitch uncertainty (deg).")
    ] = _DEFAULT_SIGMA.pitch_deg,
    sigma_box_px: Annotated[
        float, typer.Option("--sigma-box-px", help="Box-edge uncertainty (px).")
    ] = _DEFAULT_SIGMA.box_px,
    sigma_ground_slope_deg: Annotated[
        float, typer.Option("--sigma-ground-slope-deg", help="Ground slope under objects (deg).")
    ] = _DEFAULT_SIGMA.ground_slope_deg,
    selfcal: SelfcalOpt = "none",
    selfcal_roll: SelfcalRollOpt = "ground",
    target: TargetOpt = "nearest",
    position_model: PositionModelOpt = "exact",
    poi: PoiOpt = "bottom_center",
    calib: Annotated[Path | None, typer.Option("--calib", help="One calib (P2) for all frames.")] = None,
    report: ReportOpt = None,
    json_: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Distance error on KITTI with the labelled 2D boxes as detections.

    Exits with code 1 (after the results) when a frame was skipped.
    """
    if not (math.isfinite(camera_height_m) and 0 < camera_height_m <= MAX_HEIGHT_M):
        raise CamrangeError(
            f"--camera-height-m must be a positive height in metres, at most {MAX_HEIGHT_M:g}, "
            f"got {camera_height_m:g}"
        )
    if not (math.isfinite(pitch_deg) and abs(pitch_deg) <= 90):
        raise CamrangeError(f"--pitch-deg must be within +-90 degrees, got {pitch_deg:g}")
    try:
        sigma = PoseUncertainty(
            height_m=sigma_height_m,
            pitch_deg=sigma_pitch_deg,
            box_px=sigma_box_px,
            ground_slope_deg=sigma_ground_slope_deg,
        )
    except ValueError as exc:
        raise CamrangeError(f"--sigma-*: {exc}") from exc
    setup = KittiSetup(
        camera_height_m=camera_height_m,
        pitch_deg=pitch_deg,
        uncertainty=sigma,
        selfcal=selfcal,
        selfcal_roll=selfcal_roll,
        target=target,
        position_model=position_model,
        poi=poi,
    )
    _warn_selfcal_roll(selfcal, selfcal_roll)
    for d in dirs:  # every folder before the first frame: a bad one leaves no partial report
        check_kitti_folder(d)
    dirs = unique_folders(dirs)
    if calib is not None:
        try:
            check_kitti_calib(calib)
        except CamrangeError as exc:
            # a file that cannot be read is said as every input is, and as `camera from-kitti`
            # says it (`cannot read KITTI calib F: no such file`); what is wrong in it after the
            # option (`--calib F: no P2 line`)
            said = str(exc)
            raise CamrangeError(said if said.startswith("cannot read ") else f"--calib {said}") from exc
    if report is not None:
        check_out_folder("--report", report)
        _check_report_figures()
    head: dict[str, Any] = {
        "dataset": "kitti",
        "dirs": dirs,
        "method": method,
        "target": target,
        "position_model": position_model,
        "poi": poi,
        "camera_height_m": camera_height_m,
        "pitch_deg": pitch_deg,
        "uncertainty": dataclasses.asdict(sigma),
        "selfcal": selfcal,
        "selfcal_roll": selfcal_roll,
    }
    repeats: list[str] = []  # repeats left out: filled now; frames evaluated with two P2: as evaluated
    items = iter_kitti_results(dirs, setup, calib=calib, warnings=repeats)  # lists every frame first
    _run(items, head, kitti_visible_doc, report, json_, repeats)


@app.command("synth")
def synth(
    dirs: Annotated[list[Path], typer.Argument(help="Folders of frames written by `camrange synth`.")],
    method: Annotated[
        DistanceMethod, typer.Option("--method", help="Headline method (all three are reported).")
    ] = "fused",
    selfcal: SelfcalOpt = "none",
    selfcal_roll: SelfcalRollOpt = "ground",
    target: TargetOpt = "nearest",
    position_model: PositionModelOpt = "exact",
    poi: PoiOpt = "bottom_center",
    report: ReportOpt = None,
    json_: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Distance error on synthetic frames, with the boxes of the visible pixels as detections.

    Each frame is evaluated with its own camera file; frames whose camera is
    rolled beyond 30 deg are counted in one warning. Exits with code 1 (after
    the results) when a frame was skipped.
    """
    from camrange.evaluate.synth import SynthSetup, iter_synth_results, synth_visible_doc

    setup = SynthSetup(
        selfcal=selfcal, selfcal_roll=selfcal_roll, target=target, position_model=position_model, poi=poi
    )
    _warn_selfcal_roll(selfcal, selfcal_roll)
    dirs = unique_folders(dirs)
    if report is not None:
        check_out_folder("--report", report)
        _check_report_figures()
    head: dict[str, Any] = {
        "dataset": "synth",
        "dirs": dirs,
        "method": method,
        "target": target,
        "position_model": position_model,
        "poi": poi,
        "selfcal": selfcal,
        "selfcal_roll": selfcal_roll,
    }
    repeats: list[str] = []
    items = iter_synth_results(dirs, setup, repeats)  # checks every folder before the first frame
    _run(items, head, synth_visible_doc, report, json_, repeats)


def _warn_selfcal_roll(selfcal: str, selfcal_roll: str) -> None:
    """``--selfcal-roll camera`` without a roll fit does nothing: said once, the run goes on."""
    if selfcal_roll != "ground" and "roll" not in selfcal:
        typer.echo(
            "camrange: warning: --selfcal-roll has no effect without a roll fit (--selfcal pitch_roll or "
            "pitch_roll_height)",
            err=True,
        )


def _warn_rolled(results: Sequence[FrameResult]) -> None:
    """Frames whose camera is rolled beyond :data:`MAX_TILT_DEG`: said once for the run, the figures go on.

    ``camrange measure``'s warning (:func:`camrange.distance.tilt.roll_warning`)
    with the frames counted, on the roll that turns each frame's objects
    (``upright_roll_deg``: its camera file's, or the fitted one with
    ``--selfcal-roll camera``), beyond which the boxes are read as they are.
    """
    rolls = [abs(r.upright_roll_deg) for r in results if abs(r.upright_roll_deg) > MAX_TILT_DEG]
    if rolls:
        typer.echo(
            f"camrange: warning: the camera is rolled beyond {MAX_TILT_DEG:g} deg in {len(rolls)} of "
            f"{len(results)} frame(s) (up to {max(rolls):g} deg): there a box no longer tells an upright "
            "object's top and bottom, so their distances are unreliable (README: A rolled camera's boxes)",
            err=True,
        )


def _check_report_figures() -> None:
    """Refuse ``--report`` before any work when its figures cannot be drawn (no ``plot`` extra).

    Without it the report was half written and the metrics never printed.
    """
    require("matplotlib", "plot", "--report (its figures)")


def _run(
    items: Iterable[FrameResult | FrameSkipped],
    head: dict[str, Any],
    visible: Callable[[ObjectSet, str], dict[str, object]],
    report: Path | None,
    json_: bool,
    warnings: Sequence[str] = (),
) -> None:
    """Evaluate frame by frame (objects.csv flushed per frame), then summarise and print.

    *warnings* is filled by the listing of the frames (repeats left out: said
    before the first frame) and by their evaluation (``eval kitti``'s frames
    evaluated with two P2: said after the last frame's ``skipped`` line, with
    the other warnings on the results, before the figures).
    """
    for line in warnings:
        typer.echo(f"camrange: warning: {line}", err=True)
    said = len(warnings)
    method = head["method"]
    results: list[FrameResult] = []
    skipped: list[dict[str, str]] = []
    table = None
    if report is not None:
        from camrange.evaluate.report import ObjectsCsv

        report.mkdir(parents=True, exist_ok=True)
        table = ObjectsCsv(report / "objects.csv")  # a frame's rows in one write; a full disk named
    try:
        for item in items:
            if isinstance(item, FrameSkipped):
                skipped.append({"frame": item.frame, "reason": item.reason})
                typer.echo(f"camrange: skipped {item.frame}: {item.reason}", err=True)
                continue
            results.append(item)
            if table is not None:
                table.write_frame(item)
    finally:
        if table is not None:
            table.close()
    for line in warnings[said:]:
        typer.echo(f"camrange: warning: {line}", err=True)
    _warn_rolled(results)
    objects = concat_results(results)
    doc: dict[str, Any] = {
        **head,
        "n_frames": len(results),
        "skipped": skipped,
        **summarize(objects, method),
        "visible": visible(objects, method),
    }
    if head["selfcal"] != "none":
        pitches = [r.pitch_deg for r in results]
        doc["selfcal_pitch_deg"] = {
            "median": float(np.median(pitches)) if pitches else math.nan,
            "min": min(pitches, default=math.nan),
            "max": max(pitches, default=math.nan),
        }
    if report is not None:
        from camrange.evaluate.report import write_report

        doc["report"] = write_report(report, objects, doc)
    if json_:
        echo_json(doc)
    else:
        _print_summary(doc)
    if skipped:
        raise typer.Exit(1)


def _print_summary(doc: dict[str, Any]) -> None:
    typer.echo(
        f"{doc['dataset']}: {doc['n']} objects in {doc['n_frames']} frames, target {doc['target']}, "
        f"position model {doc['position_model']}, poi {doc['poi']}, selfcal {doc['selfcal']}"
    )
    typer.echo(f"  {'method':<9} {'n':>5} {'AbsRel':>7} {'RMSE m':>7} {'delta1':>7}   visible: AbsRel")
    for name, m in doc["methods"].items():
        vis = doc["visible"]["methods"][name]
        typer.echo(
            f"  {name:<9} {m['n_detected']:>5} {_fmt(m['abs_rel']):>7} {_fmt(m['rmse_m'], 3):>7} "
            f"{_fmt(m['delta1']):>7}   {_fmt(vis['abs_rel'])} (n={vis['n_detected']})"
        )
