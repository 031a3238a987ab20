"""``camrange synth street|corridor``: render synthetic frames with exact ground truth.

Each frame is written as ``<kind>_s<seed>.png`` + ``.labels.png`` +
``.instance.png`` + ``.range_m.npy`` + ``.json`` (format ``camrange-synth/1``,
see :mod:`camrange.synth.io`) in ``--out``. The frame's camera document carries
the rendered classes' heights (``class_heights_m``, unless the camera file
gives its own). ``--camera`` takes a preset name
(:data:`camrange.synth.generate.SYNTH_CAMERAS`) or a camera file.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated

import typer

from camrange.camera import Camera, load_camera
from camrange.cli._flags import MAX_WHOLE
from camrange.cli._output import echo_json, print_tables
from camrange.cli.camera import _flagged, warn_principal_point
from camrange.errors import CamrangeError
from camrange.outputs import check_out_folder
from camrange.synth import render
from camrange.synth.generate import SYNTH_CAMERAS, random_corridor, random_street, with_class_priors
from camrange.synth.io import save_rendering
from camrange.synth.scene import CLASS_SIZES_M

__all__ = [
    "MAX_SEED",
    "app",
    "camera_from_spec",
    "check_count",
    "check_distance_range",
    "check_positive",
    "check_seed",
    "parse_classes",
]

#: The most frames one command renders: a street frame takes 0.3 s and 1 MB here, a
#: corridor 0.5 s and 3 MB, so 10^5 is a day's work and 100-300 GB (more: another --seed).
MAX_FRAMES = 100_000
#: The most objects, doors or windows per frame: a corridor of 1000 people took 5 s to
#: make and render here, 10,000 took 90 s, and 10^6 would run for hours.
MAX_PER_FRAME = 1000
#: The largest seed of a frame, the largest whole-number flag (2^63 - 1): each frame's seed is
#: in its file names (``street_s<seed>.png``) and its JSON ``seed``, which a reader in another
#: language holds in a 64-bit integer. numpy's generators take any non-negative integer, and
#: 400 digits made a file name too long to write.
MAX_SEED = MAX_WHOLE

app = typer.Typer(help="Synthetic scenes with exact ground truth (streets, corridors).", no_args_is_help=True)

CameraOpt = Annotated[
    str | None,
    typer.Option("--camera", help=f"Preset ({', '.join(SYNTH_CAMERAS)}) or a camera file."),
]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the scene and the imaging noise.")]
OutOpt = Annotated[Path, typer.Option("--out", help="Output folder.")]
FramesOpt = Annotated[
    int, typer.Option("--frames", help=f"Frames to render, 1 to {MAX_FRAMES} (seeds seed, seed+1, ...).")
]
HeightOpt = Annotated[float | None, typer.Option("--camera-height-m", help="Override the camera height (m).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document.")]

#: Largest corridor size (m) accepted: far beyond any room, well inside float range.
MAX_SIZE_M = 1e4


def check_count(flag: str, value: int, lowest: int, highest: int) -> None:
    """Refuse a count of *flag* outside *lowest* to *highest* (``--frames must be from 1 to ...``)."""
    if not lowest <= value <= highest:
        raise CamrangeError(f"{flag} must be from {lowest} to {highest}, got {value}")


def check_seed(seed: int, frames: int = 1) -> None:
    """Refuse a negative ``--seed`` (numpy's generators take none), or frames' seeds beyond :data:`MAX_SEED`.

    The frames of one run take the seeds *seed* to ``seed + frames - 1``.
    """
    if seed < 0:
        raise CamrangeError(f"--seed must be a non-negative integer, got {seed}")
    last = seed + frames - 1
    if last > MAX_SEED:
        raise CamrangeError(
            f"--seed {seed} with --frames {frames} takes seeds up to {last}, beyond the largest, {MAX_SEED}"
        )


def check_positive(flag: str, value: float, unit: str = "metres", maximum: float = math.inf) -> None:
    """Refuse a value of *flag* that is not a positive, finite number of *unit* up to *maximum*."""
    if not (math.isfinite(value) and 0 < value <= maximum):
        most = f" up to {maximum:g}" if math.isfinite(maximum) else ""
        raise CamrangeError(f"{flag} must be a positive, finite number of {unit}{most}, got {value:g}")


def check_distance_range(flag: str, range_m: tuple[float, float]) -> None:
    """Refuse a ``LO HI`` distance range unless ``0 < LO <= HI`` and both are finite."""
    lo, hi = range_m
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
        raise CamrangeError(f"{flag} must be LO HI with 0 < LO <= HI (m), both finite, got {lo:g} {hi:g}")


def camera_from_spec(spec: str | None, default: str, height_m: float | None = None) -> Camera:
    """A preset camera or a camera file, optionally at another height.

    Parameters
    ----------
    spec : str or None
        Preset name (:data:`SYNTH_CAMERAS`) or a camera-file path; ``None`` for *default*.
    default : str
        Preset used when *spec* is ``None``.
    height_m : float, optional
        Camera height override (m), > 0.

    Raises
    ------
    CamrangeError
        For an unknown preset that is not a file, or a bad height.

    Notes
    -----
    A camera file whose principal point lies outside its image gets one warning
    line on stderr, as ``camera show`` gives it.
    """
    name = default if spec is None else spec
    if name in SYNTH_CAMERAS:
        camera = SYNTH_CAMERAS[name]
    elif Path(name).exists():
        camera = load_camera(name)
        warn_principal_point(camera.model, name)  # as camera show says it; the run goes on
    else:
        raise CamrangeError(
            f"--camera {name!r} is neither a preset ({', '.join(SYNTH_CAMERAS)}) nor a camera file"
        )
    if height_m is not None:
        check_positive("--camera-height-m", height_m)
        try:
            camera = camera.with_pose(camera.pose.replace(height_m=height_m))
        except ValueError as exc:  # named by the flag, not the field (`--camera-height-m: height_m must ...`)
            raise _flagged(exc, {"height_m": "--camera-height-m"}) from exc
    return camera


def parse_classes(text: str) -> tuple[str, ...]:
    """The class names of ``--classes`` (comma-separated, at least one, each known).

    Examples
    --------
    >>> parse_classes("fence, person")
    ('fence', 'person')
    """
    names = tuple(c.strip() for c in text.split(",") if c.strip())
    known = ", ".join(CLASS_SIZES_M)
    if not names:
        raise CamrangeError(
            f"--classes: give at least one class (comma-separated), got {text!r}; known: {known}"
        )
    unknown = [c for c in names if c not in CLASS_SIZES_M]
    if unknown:
        raise CamrangeError(f"--classes: unknown class {unknown[0]!r}; known: {known}")
    return names


def _report(kind: str, rows: list[dict], as_json: bool, out: Path) -> None:
    if as_json:
        echo_json({"kind": kind, "frames": rows})
        return
    from rich.table import Table

    table = Table(title=f"camrange synth {kind}")
    for col in ("frame", "objects", "visible", "nearest (m)", "farthest (m)"):
        table.add_column(col)
    for r in rows:
        d = r["distances_m"]
        table.add_row(
            Path(r["json"]).name,
            str(r["objects"]),
            str(r["visible"]),
            f"{min(d):.2f}" if d else "-",
            f"{max(d):.2f}" if d else "-",
        )
    console = print_tables(table)  # whole in a pipe or a file
    console.print(f"wrote {len(rows)} frame(s) to {out}", soft_wrap=True)


def _frame_row(path: Path, rendering) -> dict:
    seen = [o for o in rendering.objects if o.visible]
    return {
        "json": str(path),
        "seed": rendering.seed,
        "objects": len(rendering.objects),
        "visible": len(seen),
        "distances_m": [round(o.distance_m, 4) for o in seen],
    }


_CORRIDOR_FLAGS = re.compile(r"\b(width_m|height_m|length_m|doors|windows|position_m)\b")


def _as_flags(message: str) -> str:
    """A :func:`random_corridor` message with its parameter names as the CLI's flags."""
    return _CORRIDOR_FLAGS.sub(lambda m: "--" + m.group(1).replace("_", "-"), message)


@app.command("street")
def street(
    camera: CameraOpt = None,
    seed: SeedOpt = 0,
    out: OutOpt = Path("camrange-synth"),
    objects: Annotated[int, typer.Option("--objects", help=f"Objects per frame, 0 to {MAX_PER_FRAME}.")] = 8,
    distance_range_m: Annotated[
        tuple[float, float], typer.Option("--distance-range-m", help="Nearest-point distances LO HI (m).")
    ] = (2.0, 20.0),
    classes: Annotated[
        str, typer.Option("--classes", help="Comma-separated classes drawn in turn.")
    ] = "fence,pillar,person",
    frames: FramesOpt = 1,
    camera_height_m: HeightOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Objects (fences, pillars, people, cars, boxes) on a textured ground, all whole and in view."""
    check_count("--frames", frames, 1, MAX_FRAMES)
    check_seed(seed, frames)
    check_count("--objects", objects, 0, MAX_PER_FRAME)
    check_out_folder("--out", out)
    check_distance_range("--distance-range-m", distance_range_m)
    names = parse_classes(classes)
    cam = with_class_priors(camera_from_spec(camera, "paper", camera_height_m), names)
    rows = []
    for k in range(frames):
        s = seed + k
        try:
            scene = random_street(
                cam, seed=s, objects=objects, distance_range_m=distance_range_m, classes=names
            )
        except ValueError as exc:
            raise CamrangeError(str(exc)) from exc
        rendering = render(scene, cam, seed=s)
        path = save_rendering(rendering, out, f"street_s{s:04d}")
        rows.append(_frame_row(path, rendering))
    _report("street", rows, as_json, out)


@app.command("corridor")
def corridor(
    camera: CameraOpt = None,
    seed: SeedOpt = 0,
    out: OutOpt = Path("camrange-synth"),
    width_m: Annotated[float, typer.Option("--width-m", help="Corridor width (m).")] = 2.0,
    height_m: Annotated[float, typer.Option("--height-m", help="Corridor (ceiling) height (m).")] = 3.0,
    length_m: Annotated[float, typer.Option("--length-m", help="Corridor length (m).")] = 20.0,
    doors: Annotated[
        int, typer.Option("--doors", help=f"Doors on the side walls, 0 to {MAX_PER_FRAME}.")
    ] = 4,
    windows: Annotated[
        int, typer.Option("--windows", help=f"Windows on the side walls, 0 to {MAX_PER_FRAME}.")
    ] = 2,
    objects: Annotated[
        int, typer.Option("--objects", help=f"People in the corridor, 0 to {MAX_PER_FRAME}.")
    ] = 0,
    position_m: Annotated[
        tuple[float, float],
        typer.Option("--position-m", help="Camera position X Y (m); corridor centre 0 0."),
    ] = (0.0, 0.0),
    frames: FramesOpt = 1,
    camera_height_m: HeightOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """A corridor (floor, walls, ceiling, doors, windows) around the camera; 360 by default."""
    check_count("--frames", frames, 1, MAX_FRAMES)
    check_seed(seed, frames)
    for flag, count in (("--doors", doors), ("--windows", windows), ("--objects", objects)):
        check_count(flag, count, 0, MAX_PER_FRAME)
    check_out_folder("--out", out)
    for flag, value in (("--width-m", width_m), ("--height-m", height_m), ("--length-m", length_m)):
        check_positive(flag, value, maximum=MAX_SIZE_M)
    if not all(math.isfinite(v) for v in position_m):
        raise CamrangeError(f"--position-m must be finite X Y (m), got {position_m[0]:g} {position_m[1]:g}")
    cam = with_class_priors(camera_from_spec(camera, "equirect", camera_height_m), ("person",))
    rows = []
    for k in range(frames):
        s = seed + k
        try:
            scene = random_corridor(
                seed=s,
                width_m=width_m,
                height_m=height_m,
                length_m=length_m,
                doors=doors,
                windows=windows,
                objects=objects,
                position_m=position_m,
            )
        except ValueError as exc:
            raise CamrangeError(_as_flags(str(exc))) from exc
        try:
            rendering = render(scene, cam, position_m=position_m, seed=s)
        except ValueError as exc:
            raise CamrangeError(str(exc)) from exc
        path = save_rendering(rendering, out, f"corridor_s{s:04d}")
        row = _frame_row(path, rendering)
        row.update(width_m=width_m, height_m=height_m, length_m=length_m, camera_height_m=cam.pose.height_m)
        rows.append(row)
    _report("corridor", rows, as_json, out)
