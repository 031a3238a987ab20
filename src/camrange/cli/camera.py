"""``camrange camera``: create camera files from flags or a KITTI calib file, and inspect them.

The camera file format is documented in :mod:`camrange.camera.io`. Flags carry
the names of the camera-file fields (``--fx``, ``--horizontal-fov-deg``,
``--height-m``, ...); uncertainty fields take a ``--sigma-`` prefix. Helpers
here (:func:`parse_size`, :func:`pose_from_flags`, :func:`write_camera`) are
shared with ``camrange calibrate``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from camrange.camera import (
    CAMERA_MODELS,
    Camera,
    Equirectangular,
    Fisheye,
    FisheyeProjection,
    FovLinear,
    ModelName,
    Pinhole,
    Pose,
    PoseUncertainty,
    camera_to_dict,
    model_name,
    pinhole_from_fov,
    read_kitti_calib,
    read_opencv_yaml,
    save_camera,
)
from camrange.camera._math import FOCAL_RANGE_PX, MAX_IMAGE_SIDE_PX, principal_point_outside
from camrange.camera.fisheye import radius_of_angle
from camrange.camera.io import OPENCV_SUFFIXES, read_camera_file_and_format, written_number
from camrange.cli._output import dump_json, echo_json
from camrange.errors import CamrangeError
from camrange.outputs import check_out_file, check_outputs_spare_inputs, is_dash, is_stdout

__all__ = [
    "app",
    "check_out",
    "check_stdout_without_json",
    "describe",
    "format_description",
    "parse_size",
    "pose_from_flags",
    "read_opencv",
    "write_camera",
    "written_to",
]

app = typer.Typer(help="Camera files: create, convert from KITTI or OpenCV, show.", no_args_is_help=True)

#: Flags each model accepts, besides --size and the pose/uncertainty flags.
MODEL_FLAGS: dict[str, tuple[str, ...]] = {
    "pinhole": (
        "fx",
        "fy",
        "cx",
        "cy",
        "k1",
        "k2",
        "p1",
        "p2",
        "k3",
        "horizontal_fov_deg",
        "vertical_fov_deg",
    ),
    "fov_linear": ("horizontal_fov_deg", "vertical_fov_deg"),
    "fisheye": ("projection", "fov_deg", "fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"),
    "equirectangular": (),
}

_UNCERTAINTY_FLAGS = {
    "height_m": "--sigma-height-m",
    "pitch_deg": "--sigma-pitch-deg",
    "box_px": "--sigma-box-px",
    "ground_slope_deg": "--sigma-ground-slope-deg",
}


def flag(name: str) -> str:
    """The command-line flag of an API argument: ``horizontal_fov_deg`` -> ``--horizontal-fov-deg``."""
    return "--" + name.replace("_", "-")


def parse_size(text: str, option: str = "--size") -> tuple[int, int]:
    """Parse ``WxH`` (pixels) as ``(width, height)``, naming *option* on error.

    Examples
    --------
    >>> parse_size("1242x375")
    (1242, 375)
    """
    w, sep, h = text.strip().lower().partition("x")
    for name, side in (("width", w), ("height", h)):
        if sep and side.strip().isdigit() and len(side.strip()) > 20:  # not echoed: 5000 digits, 5078 chars
            raise CamrangeError(
                f"{option}: {name} must be at most {MAX_IMAGE_SIDE_PX} px, got {written_number(side)}"
            )
    try:
        width, height = int(w), int(h)
    except ValueError:
        width = height = 0
    if not sep or width <= 0 or height <= 0:
        shown = repr(text) if len(text) <= 40 else f"{text[:30]!r}... ({len(text)} characters)"
        raise CamrangeError(f"{option} must be WxH in whole pixels of at least 1, e.g. 640x480, got {shown}")
    return width, height


def _flagged(exc: ValueError, flags: dict[str, str]) -> CamrangeError:
    """Re-word a dataclass ``ValueError`` ("fx must be ...") to name the flag ("--fx must be ...")."""
    message = str(exc)
    first, _, rest = message.partition(" ")
    if first == "uncertainty":
        name, _, rest = rest.partition(" ")
        if name in _UNCERTAINTY_FLAGS:
            return CamrangeError(f"{_UNCERTAINTY_FLAGS[name]} {rest}")
    if first in ("width", "height") or message.startswith("an equirectangular image"):
        return CamrangeError(f"--size: {message}")
    if first in flags:
        return CamrangeError(f"{flags[first]} {rest}")
    if first == "k1..k4" and "k1" in flags:  # the Kannala-Brandt fold: every field it names, by its flag
        return CamrangeError(re.sub(r"\bfov_deg\b", flags.get("fov_deg", "--fov-deg"), f"--k1..--k4 {rest}"))
    return CamrangeError(message)


def pose_from_flags(
    height_m: float, pitch_deg: float = 0.0, roll_deg: float = 0.0, yaw_deg: float = 0.0
) -> Pose:
    """A :class:`Pose` from the pose flags; a bad value names its flag."""
    try:
        return Pose(height_m, pitch_deg, roll_deg, yaw_deg)
    except ValueError as exc:
        raise _flagged(exc, {n: flag(n) for n in ("height_m", "pitch_deg", "roll_deg", "yaw_deg")}) from exc


def _uncertainty(
    height_m: float | None,
    pitch_deg: float | None,
    box_px: float | None,
    ground_slope_deg: float | None = None,
) -> PoseUncertainty:
    values = {
        "height_m": height_m,
        "pitch_deg": pitch_deg,
        "box_px": box_px,
        "ground_slope_deg": ground_slope_deg,
    }
    try:
        return PoseUncertainty(**{k: v for k, v in values.items() if v is not None})
    except ValueError as exc:
        raise _flagged(exc, {}) from exc


#: What ``camera new``/``from-kitti``/``from-opencv`` do without ``--json``, or without ``--out``.
_CAMERA_INSTEAD = (
    "leave out --json (the camera file is printed) or --out (the --json document holds the camera)"
)


def check_stdout_without_json(option: str, path: Path | None, as_json: bool, instead: str) -> None:
    """Refuse a camera file to standard output with ``--json``, whose document would go there too.

    *path* is standard output as ``-`` or by another name
    (:func:`~camrange.outputs.is_stdout`); *instead* says what to do other
    than giving a file, in the command's terms.

    Raises
    ------
    CamrangeError
        ``--out - and --json would both write standard output; give --out
        FILE, or INSTEAD``.
    """
    if as_json and path is not None and is_stdout(path):
        raise CamrangeError(
            f"{option} {path} and --json would both write standard output; give {option} FILE, or {instead}"
        )


def check_out(out: Path | None, as_json: bool = False, instead: str = _CAMERA_INSTEAD) -> None:
    """Refuse an ``--out`` that cannot become a camera file (an existing folder), before any work.

    ``-`` is standard output (:func:`write_camera`), refused with *as_json*
    (``--json``), whose document would go there too
    (:func:`check_stdout_without_json`, saying *instead*).
    """
    if out is not None:
        check_stdout_without_json("--out", out, as_json, instead)
        check_out_file("--out", out, "camera file", "camera.json", stdout=True)


def written_to(path: Path) -> str:
    """How a ``wrote ...`` line names *path*: ``standard output`` for ``-``, else the path."""
    return "standard output" if is_dash(path) else str(path)


def write_camera(camera: Camera, out: Path | None, as_json: bool = False) -> None:
    """Save *camera* to *out* and say so, or print the camera file on stdout without *out*.

    With *as_json* the message is a JSON document ``{"path": ..., "camera": {...}}``.
    An *out* of ``-`` prints the camera file on stdout, as no *out* does; the
    message (``wrote standard output: ...``) then goes to stderr, as it does
    when *out* is stdout by another name (``/dev/stdout``:
    :func:`~camrange.outputs.is_stdout`), never after the camera file on
    stdout. The commands refuse such an *out* with *as_json*
    (:func:`check_out`): the document would not be on stdout.
    """
    if out is None and not as_json:
        typer.echo(dump_json(camera_to_dict(camera)))
        return
    if out is not None and is_dash(out):
        typer.echo(dump_json(camera_to_dict(camera)))
    elif out is not None:
        save_camera(camera, out)
    said_on_stderr = out is not None and is_stdout(out)
    if as_json:
        doc = {"path": None if out is None else str(out), "camera": camera_to_dict(camera)}
        typer.echo(dump_json(doc), err=said_on_stderr)
    elif out is not None:  # always: without out nor as_json, the camera file was printed above
        typer.echo(f"wrote {written_to(out)}: {_one_line(camera)}", err=said_on_stderr)


def read_opencv(path: Path) -> Pinhole:
    """:func:`~camrange.camera.read_opencv_yaml`, each of its warnings one line on stderr."""
    warnings: list[str] = []
    model = read_opencv_yaml(path, warnings)
    for warning in warnings:
        typer.echo(f"camrange: warning: {warning}", err=True)
    return model


def _read_camera(path: Path) -> Camera | Pinhole:
    """:func:`~camrange.camera.io.read_camera_file`, each of its warnings one line on stderr."""
    return _read_camera_and_format(path)[0]


def _read_camera_and_format(path: Path) -> tuple[Camera | Pinhole, str]:
    """:func:`~camrange.camera.io.read_camera_file_and_format`, each warning one line on stderr."""
    warnings: list[str] = []
    loaded, fmt = read_camera_file_and_format(path, warnings)
    for warning in warnings:
        typer.echo(f"camrange: warning: {warning}", err=True)
    return loaded, fmt


def warn_principal_point(model: Any, where: str = "", flags: bool = False) -> None:
    """One warning line on stderr when *model*'s principal point lies outside its image.

    *where* (a file) starts the line; with *flags* the values are named by
    their flags (``--cx 960``), else by their fields (``cx 960``).
    """
    outside = principal_point_outside(model)
    if outside:
        values = ", ".join(f"{flag(n) if flags else n} {getattr(model, n):g}" for n in outside)
        typer.echo(
            f"camrange: warning: {where + ': ' if where else ''}principal point {values} lies outside the "
            f"{model.width}x{model.height} image; the intrinsics may be for another resolution",
            err=True,
        )


def _one_line(camera: Camera) -> str:
    hfov, vfov = camera.field_of_view_deg()
    pose = camera.pose
    return (
        f"{model_name(camera.model)} {camera.width}x{camera.height}, FOV {hfov:.2f} x {vfov:.2f} deg, "
        f"height {pose.height_m:g} m, pitch {pose.pitch_deg:g} deg, roll {pose.roll_deg:g} deg"
        + (f", yaw {pose.yaw_deg:g} deg" if pose.yaw_deg else "")
    )


# -- camera new ---------------------------------------------------------------------


def _build_model(model: str, width: int, height: int, v: dict[str, Any]) -> Any:
    """Construct the camera model from the flag values *v* (None = not given)."""
    given = {k for k, x in v.items() if x is not None}
    allowed = set(MODEL_FLAGS[model])
    extra = sorted(given - allowed, key=list(v).index)
    if extra:
        takes = ", ".join(flag(f) for f in MODEL_FLAGS[model]) or "only --size"
        raise CamrangeError(f"{flag(extra[0])} does not apply to --model {model} (it takes {takes})")
    cx = v["cx"] if v["cx"] is not None else (width - 1) / 2.0
    cy = v["cy"] if v["cy"] is not None else (height - 1) / 2.0
    if model == "pinhole":
        if v["fx"] is not None and v["horizontal_fov_deg"] is not None:
            raise CamrangeError("give either --fx or --horizontal-fov-deg, not both")
        if v["fx"] is None:
            if v["horizontal_fov_deg"] is None:
                raise CamrangeError("--model pinhole needs --fx (px) or --horizontal-fov-deg")
            if not 0 < v["horizontal_fov_deg"] < 180:
                raise CamrangeError(
                    f"--horizontal-fov-deg must be in (0, 180), got {v['horizontal_fov_deg']}"
                )
            if v["vertical_fov_deg"] is not None and not 0 < v["vertical_fov_deg"] < 180:
                raise CamrangeError(f"--vertical-fov-deg must be in (0, 180), got {v['vertical_fov_deg']}")
            base = pinhole_from_fov(v["horizontal_fov_deg"], v["vertical_fov_deg"], width, height)
            fx, fy = base.fx, base.fy if v["fy"] is None else v["fy"]
        else:
            if v["vertical_fov_deg"] is not None:
                raise CamrangeError("--vertical-fov-deg goes with --horizontal-fov-deg, not with --fx")
            fx = v["fx"]
            fy = v["fy"] if v["fy"] is not None else fx
        dist = {k: v[k] for k in ("k1", "k2", "p1", "p2", "k3") if v[k] is not None}
        return Pinhole(fx, fy, cx, cy, width, height, **dist)
    if model == "fov_linear":
        h, vv = v["horizontal_fov_deg"], v["vertical_fov_deg"]
        if h is None and vv is None:
            raise CamrangeError("--model fov_linear needs --horizontal-fov-deg and/or --vertical-fov-deg")
        for name, value in (("horizontal_fov_deg", h), ("vertical_fov_deg", vv)):
            if value is not None and not 0 < value < 180:
                raise CamrangeError(f"{flag(name)} must be in (0, 180) degrees, got {value}")
        # a missing one follows from equal pixels per degree across both axes
        if h is None:
            h = vv * (width - 1) / max(height - 1, 1)
            if not h < 180:
                raise CamrangeError(f"derived horizontal FOV {h:.1f} deg >= 180: give --horizontal-fov-deg")
        if vv is None:
            vv = h * (height - 1) / max(width - 1, 1)
            if not vv < 180:
                raise CamrangeError(f"derived vertical FOV {vv:.1f} deg >= 180: give --vertical-fov-deg")
        return FovLinear(h, vv, width, height)
    if model == "fisheye":
        if v["projection"] is None:
            raise CamrangeError("--model fisheye needs --projection (" + ", ".join(_projections()) + ")")
        k = (v["k1"] or 0.0, v["k2"] or 0.0, v["k3"] or 0.0, v["k4"] or 0.0)
        if v["projection"] != "kannala_brandt" and any(v[n] is not None for n in ("k1", "k2", "k3", "k4")):
            raise CamrangeError("--k1..--k4 apply only to --projection kannala_brandt")
        fov = v["fov_deg"] if v["fov_deg"] is not None else 180.0
        if v["fx"] is None:
            if v["fy"] is not None:
                raise CamrangeError("--fy needs --fx (or give neither to fit the image circle to the image)")
            if not 0 < fov <= 360:
                raise CamrangeError(f"--fov-deg must be in (0, 360], got {fov}")
            edge = float(radius_of_angle(v["projection"], np.radians(fov) / 2.0, k))
            focal = min(width, height) / 2.0 / edge if edge else math.inf  # fits the image circle
            lo, hi = FOCAL_RANGE_PX
            if math.isfinite(edge) and not lo <= focal <= hi:
                coefs = ", ".join(f"{flag(n)} {v[n]:g}" for n in ("k1", "k2", "k3", "k4") if v[n] is not None)
                what = "not positive" if edge <= 0 else f"{focal:.3g} px, outside {lo:g} to {hi:g}"
                raise CamrangeError(
                    f"--k1..--k4 ({coefs}) give the edge of --fov-deg {fov:g} the radius {edge:.3g} at unit "
                    f"focal length, so the focal length that fits the image circle to the image is {what}: "
                    "give --fx, a smaller --fov-deg or other coefficients"
                )
            base = Fisheye.from_fov(v["projection"], fov, width, height, k)
            return dataclasses.replace(base, cx=cx, cy=cy)
        fy = v["fy"] if v["fy"] is not None else v["fx"]
        return Fisheye(v["projection"], v["fx"], fy, cx, cy, width, height, fov, *k)
    return Equirectangular(width, height)


def _projections() -> tuple[str, ...]:
    from typing import get_args

    return get_args(FisheyeProjection)


@app.command("new")
def new(
    model: Annotated[
        ModelName, typer.Option("--model", help="Camera model: " + ", ".join(CAMERA_MODELS) + ".")
    ],
    size: Annotated[str, typer.Option("--size", help="Image size WxH (px).")],
    height_m: Annotated[float, typer.Option("--height-m", help="Camera height above the ground (m).")],
    pitch_deg: Annotated[
        float, typer.Option("--pitch-deg", help="Downward tilt of the optical axis (deg).")
    ] = 0.0,
    roll_deg: Annotated[
        float, typer.Option("--roll-deg", help="Roll about the optical axis (deg, + right down).")
    ] = 0.0,
    yaw_deg: Annotated[float, typer.Option("--yaw-deg", help="Heading (deg, + right).")] = 0.0,
    fx: Annotated[float | None, typer.Option("--fx", help="Focal length (px) (pinhole, fisheye).")] = None,
    fy: Annotated[
        float | None, typer.Option("--fy", help="Vertical focal length (px); default --fx.")
    ] = None,
    cx: Annotated[
        float | None, typer.Option("--cx", help="Principal point column (px); default centre.")
    ] = None,
    cy: Annotated[
        float | None, typer.Option("--cy", help="Principal point row (px); default centre.")
    ] = None,
    k1: Annotated[
        float | None, typer.Option("--k1", help="Radial distortion (pinhole) / KB coefficient.")
    ] = None,
    k2: Annotated[
        float | None, typer.Option("--k2", help="Radial distortion (pinhole) / KB coefficient.")
    ] = None,
    k3: Annotated[
        float | None, typer.Option("--k3", help="Radial distortion (pinhole) / KB coefficient.")
    ] = None,
    k4: Annotated[float | None, typer.Option("--k4", help="Kannala-Brandt coefficient (fisheye).")] = None,
    p1: Annotated[float | None, typer.Option("--p1", help="Tangential distortion (pinhole).")] = None,
    p2: Annotated[float | None, typer.Option("--p2", help="Tangential distortion (pinhole).")] = None,
    horizontal_fov_deg: Annotated[
        float | None,
        typer.Option(
            "--horizontal-fov-deg", help="Horizontal FOV (deg) (fov_linear; pinhole instead of --fx)."
        ),
    ] = None,
    vertical_fov_deg: Annotated[
        float | None,
        typer.Option(
            "--vertical-fov-deg", help="Vertical FOV (deg) (fov_linear; pinhole with --horizontal-fov-deg)."
        ),
    ] = None,
    projection: Annotated[
        FisheyeProjection | None, typer.Option("--projection", help="Fisheye projection.")
    ] = None,
    fov_deg: Annotated[
        float | None, typer.Option("--fov-deg", help="Fisheye full field of view (deg); 180.")
    ] = None,
    sigma_height_m: Annotated[
        float | None, typer.Option("--sigma-height-m", help="Height uncertainty (m).")
    ] = None,
    sigma_pitch_deg: Annotated[
        float | None, typer.Option("--sigma-pitch-deg", help="Pitch uncertainty (deg).")
    ] = None,
    sigma_box_px: Annotated[float | None, typer.Option("--sigma-box-px", help="Box-edge error (px).")] = None,
    sigma_ground_slope_deg: Annotated[
        float | None,
        typer.Option("--sigma-ground-slope-deg", help="Ground slope under objects (deg); 0 = flat."),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("-o", "--out", help="Camera file to write; stdout without it, or with -.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON document (path and camera).")] = False,
) -> None:
    """Create a camera file from flags (one flag per camera-file field)."""
    check_out(out, as_json)
    width, height = parse_size(size)
    values = {
        "fx": fx,
        "fy": fy,
        "cx": cx,
        "cy": cy,
        "k1": k1,
        "k2": k2,
        "k3": k3,
        "k4": k4,
        "p1": p1,
        "p2": p2,
        "horizontal_fov_deg": horizontal_fov_deg,
        "vertical_fov_deg": vertical_fov_deg,
        "projection": projection,
        "fov_deg": fov_deg,
    }
    try:
        cam_model = _build_model(model, width, height, values)
    except ValueError as exc:
        if isinstance(exc, CamrangeError):
            raise
        raise _flagged(exc, {n: flag(n) for n in values}) from exc
    pose = pose_from_flags(height_m, pitch_deg, roll_deg, yaw_deg)
    sigmas = _uncertainty(sigma_height_m, sigma_pitch_deg, sigma_box_px, sigma_ground_slope_deg)
    warn_principal_point(cam_model, flags=True)
    write_camera(Camera(cam_model, pose, sigmas), out, as_json)


@app.command("from-kitti")
def from_kitti(
    calib: Annotated[Path, typer.Argument(help="KITTI calib .txt file (P0..P3 lines).")],
    size: Annotated[
        str, typer.Option("--size", help="Image size WxH (px); KITTI frames are about 1242x375.")
    ],
    height_m: Annotated[
        float, typer.Option("--height-m", help="Camera height above the ground (m); KITTI: 1.65.")
    ],
    pitch_deg: Annotated[float, typer.Option("--pitch-deg", help="Downward tilt (deg).")] = 0.0,
    roll_deg: Annotated[float, typer.Option("--roll-deg", help="Roll (deg).")] = 0.0,
    matrix: Annotated[
        str, typer.Option("--matrix", help="Projection matrix to read (P2: left colour camera).")
    ] = "P2",
    out: Annotated[
        Path | None, typer.Option("-o", "--out", help="Camera file to write; stdout without it, or with -.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON document (path and camera).")] = False,
) -> None:
    """Create a pinhole camera file from a KITTI calib file's projection matrix."""
    width, height = parse_size(size)
    if matrix not in ("P0", "P1", "P2", "P3"):
        raise CamrangeError(f"--matrix must be one of P0, P1, P2, P3, got {matrix!r}")
    check_out(out, as_json)
    check_outputs_spare_inputs({"--out": out}, [calib])
    warnings: list[str] = []
    model, centre = read_kitti_calib(calib, width, height, matrix, warnings)
    for warning in warnings:
        typer.echo(f"camrange: warning: {warning}", err=True)
    warn_principal_point(model, f"{calib} ({matrix}, --size {width}x{height})")
    write_camera(Camera(model, pose_from_flags(height_m, pitch_deg, roll_deg)), out, as_json)
    if out is not None:
        x, y, z = (float(c) for c in centre)
        typer.echo(
            f"{matrix} camera centre in the camera-0 frame: x {x:+.4f} m, y {y:+.4f} m, z {z:+.4f} m",
            err=as_json or is_stdout(out),  # never after a JSON document or the camera file on stdout
        )


@app.command("from-opencv")
def from_opencv(
    calibration: Annotated[
        Path,
        typer.Argument(help="OpenCV calibration file (.yml, .yaml, .xml, .json: camera_matrix, ...)."),
    ],
    height_m: Annotated[float, typer.Option("--height-m", help="Camera height above the ground (m).")],
    pitch_deg: Annotated[float, typer.Option("--pitch-deg", help="Downward tilt (deg).")] = 0.0,
    roll_deg: Annotated[float, typer.Option("--roll-deg", help="Roll (deg).")] = 0.0,
    out: Annotated[
        Path | None, typer.Option("-o", "--out", help="Camera file to write; stdout without it, or with -.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON document (path and camera).")] = False,
) -> None:
    """Create a pinhole camera file from an OpenCV calibration and the camera's pose."""
    if calibration.suffix and calibration.suffix.lower() not in OPENCV_SUFFIXES:  # a pipe: no suffix
        suffixes = ", ".join(sorted(OPENCV_SUFFIXES))
        raise CamrangeError(f"{calibration}: an OpenCV calibration file ends in {suffixes}")
    check_out(out, as_json)
    check_outputs_spare_inputs({"--out": out}, [calibration])
    model = read_opencv(calibration)
    warn_principal_point(model, str(calibration))
    write_camera(Camera(model, pose_from_flags(height_m, pitch_deg, roll_deg)), out, as_json)


# -- camera show --------------------------------------------------------------------


def describe(camera: Camera | None, model: Any, source: str, fmt: str) -> dict[str, Any]:
    """The ``camera show --json`` document of a camera (or of a pose-less model).

    Keys: ``source``, ``format``, ``model``, ``intrinsics``, ``pose``,
    ``uncertainty``, ``class_heights_m``, ``horizontal_fov_deg``,
    ``vertical_fov_deg``, ``horizon_row_px``, ``blind_area_m``; the last two
    (and ``pose``) are ``null`` without a pose or where not defined (``horizon_row_px``
    when no horizon is in view: see :meth:`~camrange.camera.Camera.horizon_row`), as
    in ``camrange range --json``.
    """
    hfov, vfov = Camera(model, Pose(1.0)).field_of_view_deg()
    doc: dict[str, Any] = {
        "source": source,
        "format": fmt,
        "model": model_name(model),
        "intrinsics": dataclasses.asdict(model),
        "pose": None,
        "uncertainty": None,
        "class_heights_m": {},
        "horizontal_fov_deg": hfov,
        "vertical_fov_deg": vfov,
        "horizon_row_px": None,
        "blind_area_m": None,
    }
    if camera is not None:
        doc.update(
            pose=dataclasses.asdict(camera.pose),
            uncertainty=dataclasses.asdict(camera.uncertainty),
            class_heights_m={k: list(v) for k, v in camera.class_heights_m.items()},
            horizon_row_px=camera.horizon_row(),
            blind_area_m=camera.blind_area_m(),
        )
    return doc


def _fields(values: dict[str, Any]) -> str:
    return "  ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in values.items())


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def format_description(doc: dict[str, Any]) -> str:
    """Human-readable lines of a :func:`describe` document."""
    intr = dict(doc["intrinsics"])
    size = f"{intr.pop('width')}x{intr.pop('height')}"
    lines = [
        f"source         {doc['source']} ({doc['format']})",
        f"model          {doc['model']} {size}",
        f"intrinsics     {_fields(intr) or '-'}",
    ]
    if doc["pose"] is None:
        lines.append("pose           none in the file (give --height-m to see horizon and blind area)")
    else:
        lines.append(f"pose           {_fields(doc['pose'])}")
        lines.append(f"uncertainty    {_fields(doc['uncertainty'])}")
        for name, (mean, sd) in doc["class_heights_m"].items():
            lines.append(f"class height   {name}: {mean:g} m (sd {sd:g} m)")
    lines.append(
        f"field of view  horizontal {doc['horizontal_fov_deg']:.3f} deg, "
        f"vertical {doc['vertical_fov_deg']:.3f} deg"
    )
    if doc["pose"] is not None:
        row = doc["horizon_row_px"]
        rows = doc["intrinsics"]["height"]
        if not _finite(row):
            lines.append("horizon row    none (no horizon in view)")
        elif -0.5 <= row <= rows - 0.5:
            lines.append(f"horizon row    {row:.2f} px (rows below it see the ground)")
        else:
            lines.append(f"horizon row    {row:.2f} px (outside the image's {rows} rows)")
        b = doc["blind_area_m"]
        lines.append(
            f"blind area     {b:.3f} m (nearest ground straight ahead in view)"
            if _finite(b)
            else "blind area     none (no ground straight ahead in view)"
        )
    return "\n".join(lines)


@app.command("show")
def show(
    path: Annotated[
        Path,
        typer.Argument(help="Camera file (camrange JSON) or OpenCV calibration (YAML, XML or JSON)."),
    ],
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
    height_m: Annotated[
        float | None,
        typer.Option("--height-m", help="Override the height (m); needed for an OpenCV calibration."),
    ] = None,
    pitch_deg: Annotated[float | None, typer.Option("--pitch-deg", help="Override the pitch (deg).")] = None,
    roll_deg: Annotated[float | None, typer.Option("--roll-deg", help="Override the roll (deg).")] = None,
) -> None:
    """Print a camera file: model and fields, pose, FOVs, horizon row and blind area."""
    given = {"height_m": height_m, "pitch_deg": pitch_deg, "roll_deg": roll_deg}
    overrides: dict[str, float] = {k: v for k, v in given.items() if v is not None}
    camera: Camera | None
    model: Any
    # an OpenCV calibration by its suffix, or by its text (a pipe has none); its format by its text
    loaded, fmt = _read_camera_and_format(path)
    if not isinstance(loaded, Camera):
        model = loaded
        camera = None
        if "height_m" in overrides:
            camera = Camera(model, pose_from_flags(**overrides))
        elif overrides:
            raise CamrangeError(f"{path} holds no pose: give --height-m with --pitch-deg/--roll-deg")
    else:
        camera = loaded
        model = camera.model
        if overrides:
            p = dataclasses.asdict(camera.pose) | overrides
            camera = camera.with_pose(pose_from_flags(**p))
    warn_principal_point(model, str(path))
    doc = describe(camera, model, str(path), fmt)
    if json_out:
        echo_json(doc)
    else:
        typer.echo(format_description(doc))
