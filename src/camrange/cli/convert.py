"""``camrange convert``: reproject an image between equirectangular, fisheye, perspective and cube map.

One resampling through :mod:`camrange.omni.project` of the input turned
upright by its EXIF orientation, as ``layout`` and ``measure`` read photos
(every channel and bit depth kept; the output carries no EXIF, so it shows the
way the input does). The input camera is the whole 2:1 image (``--from
equirect``), a centred fisheye or pinhole of
``--from-projection``/``--from-fov-deg`` (or the intrinsics of a camera file,
``--from-camera``), or a cube map whose layout (dice 4:3 or strip 6:1) is read
from its shape. The output camera is a centred fisheye (``--projection``,
``--fov-deg``, the image circle filling the shorter side), a perspective view
(``--fov-deg`` horizontal, between the outer pixel edges), a cube map
(``--layout``, faces of ``--fov-deg``, 90 by default) or an equirectangular
panorama.

Angles (``--yaw-deg`` + right, ``--pitch-deg`` + down, ``--roll-deg`` + right
side down, as a camera's pose) are the orientation of the fisheye,
perspective or cube camera in the equirectangular panorama, in both
directions (``--from equirect`` and ``--to equirect``), so that converting
back with the same angles undoes a conversion; between two equirectangular
images or two other cameras they are the output's orientation in the
input's frame.

Without ``--size`` the output keeps the input's resolution at its centre
(the same pixels per radian as the input's focal length). That size grows
without bound as a perspective view nears 180 degrees or an input's field of
view nears 0; past 16384 px a side or 8192 x 8192 px in all it is an error
that names the size and asks for ``--size`` (a silently smaller image would
not keep the resolution, and a larger one would not fit in memory).

Fields of view are checked before the image is read: a perspective one in
(0, 180) degrees, a fisheye one in (0, its projection's largest] (180 for
orthographic, 360 for the others but stereographic's 359.64), a cube face's
in [90, 180).
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import cv2
import numpy as np
import typer

from camrange import imagefiles
from camrange.camera import (
    Camera,
    Equirectangular,
    Fisheye,
    FisheyeProjection,
    FovLinear,
    Pinhole,
    Pose,
    camera_to_dict,
    load_camera_model,
    pinhole_from_fov,
    radius_of_angle,
    save_camera,
)
from camrange.camera.base import CameraModel, model_name
from camrange.camera.fisheye import _MAX_THETA  # each projection's own limit, as Fisheye checks it
from camrange.cli._output import dump_json, echo_json
from camrange.cli.camera import check_stdout_without_json
from camrange.errors import CamrangeError
from camrange.omni.cube import CubeMap, equirect_to_cube, join_cube, split_cube
from camrange.omni.project import Interpolation, remap, valid_mask, view_rotation
from camrange.outputs import check_out_file, check_outputs_spare_inputs, is_dash
from camrange.viz.files import check_picture_path

__all__ = ["ImageFormat", "convert"]

ImageFormat = Literal["equirect", "fisheye", "perspective", "cube"]
CubeFileLayout = Literal["dice", "strip"]
_MAX_SIDE = 16384
#: The largest output size derived from the input (no ``--size``): 8192 x 8192 px,
#: about 1.3 GB of sampling maps at the peak.
_MAX_DEFAULT_PIXELS = 8192 * 8192
#: The field of view (deg) of an input or output camera given without ``--fov-deg``/``--from-fov-deg``.
_DEFAULT_FOV_DEG: dict[str, float] = {"fisheye": 180.0, "perspective": 90.0, "cube": 90.0}


def _read_image(path: Path) -> tuple[np.ndarray, str]:
    """The image upright by its EXIF orientation, as ``layout`` and ``measure`` read photos.

    Every channel and bit depth is kept. The text is what a size in a message
    adds when the orientation swapped the sides (else ``""``).
    """
    img, orientation = imagefiles.read_image_file(path)  # read once (a FIFO too), decoded from memory
    h, w = img.shape[:2]
    turned = (
        f" (turned upright by its EXIF orientation {orientation}; stored {h}x{w})" if orientation >= 5 else ""
    )
    return img, turned


def _parse_size(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+))?\s*", text)
    if not m:
        raise CamrangeError(f"--size must be WxH (e.g. 1024x768) or N, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2)) if m.group(2) else w
    if not (0 < w <= _MAX_SIDE and 0 < h <= _MAX_SIDE):
        raise CamrangeError(f"--size sides must be 1..{_MAX_SIDE} px, got {w}x{h}")
    return w, h


def _finite(option: str, value: float | None) -> None:
    if value is not None and not math.isfinite(value):
        raise CamrangeError(f"{option} must be a finite number, got {value}")


def _fov_deg(option: str, value: float | None, kind: ImageFormat, projection: FisheyeProjection) -> float:
    """The field of view of a *kind* camera (its default for None), in the range its model can take.

    An equirectangular image sees the whole sphere: 360, and *value* is not used.
    Raises :class:`CamrangeError` naming *option* and the range otherwise.
    """
    if kind == "equirect":
        return 360.0
    fov = _DEFAULT_FOV_DEG[kind] if value is None else value
    half = math.radians(fov) / 2.0 if math.isfinite(fov) else math.nan
    if kind == "perspective":
        where, ok = "(0, 180) for a perspective image", 0.0 < fov < 180.0 and math.tan(half) > 0.0
    elif kind == "cube":
        where, ok = "[90, 180) for cube faces", 90.0 <= fov < 180.0
    else:
        limit = min(360.0, 2.0 * math.degrees(_MAX_THETA[projection]))
        article = "an" if projection[0] in "aeiou" else "a"
        where = f"(0, {limit:g}] for {article} {projection} fisheye"
        ok = 0.0 < fov <= limit and float(radius_of_angle(projection, np.asarray(half))) > 0.0
    if not ok:  # NaN fails every comparison
        raise CamrangeError(f"{option} must be in {where}, got {fov:g}")
    return fov


def _default_size(w_px: float, h_px: float, what: str) -> tuple[int, int]:
    """The output size that keeps the input's resolution, or an error asking for ``--size``.

    Parameters
    ----------
    w_px, h_px : float
        The derived width and height (px); may be huge or infinite.
    what : str
        The output, for the message (``"a 179.99-degree perspective view"``).
    """
    if not (math.isfinite(w_px) and math.isfinite(h_px)) or max(w_px, h_px) > 1e9:
        shown = "more than 1e9 px a side"
    else:
        w, h = max(8, round(w_px)), max(8, round(h_px))
        if w <= _MAX_SIDE and h <= _MAX_SIDE and w * h <= _MAX_DEFAULT_PIXELS:
            return w, h
        shown = f"{w}x{h} px"
    raise CamrangeError(
        f"the output, {what} at the input's resolution, would be {shown}; without --size it may be "
        f"at most {_MAX_SIDE} px a side and 8192x8192 px in all: give --size WxH"
    )


def _cube_layout_of(img: np.ndarray, path: Path, turned: str = "") -> CubeFileLayout:
    h, w = img.shape[:2]
    if 3 * w == 4 * h and h % 3 == 0:
        return "dice"
    if w == 6 * h:
        return "strip"
    raise CamrangeError(f"{path}: a cube map must be a 4:3 dice or a 6:1 strip, got {w}x{h}{turned}")


def _source(
    img: np.ndarray,
    path: Path,
    kind: ImageFormat,
    projection: FisheyeProjection,
    fov_deg: float,
    camera_file: Path | None,
    turned: str = "",
) -> tuple[CameraModel, np.ndarray]:
    """The input camera and image; *turned* (:func:`_read_image`) follows the image's size in messages."""
    h, w = img.shape[:2]
    if kind == "equirect":
        if w != 2 * h:
            raise CamrangeError(f"{path}: an equirectangular image must be 2:1, got {w}x{h}{turned}")
        return Equirectangular(w, h), img
    if kind == "cube":
        layout = _cube_layout_of(img, path, turned)
        strip = img if layout == "strip" else np.asarray(join_cube(split_cube(img, "dice"), "strip"))
        return CubeMap(h if layout == "strip" else h // 3, fov_deg), strip
    if camera_file is not None:
        dropped: list[str] = []  # an OpenCV file's skew, as camera show and from-opencv say it
        model = load_camera_model(camera_file, dropped)  # an OpenCV file, without pose, will do
        for warning in dropped:
            typer.echo(f"camrange: warning: {warning}", err=True)
        wanted = (Fisheye,) if kind == "fisheye" else (Pinhole, FovLinear)
        if not isinstance(model, wanted):
            name = type(model).__name__
            raise CamrangeError(f"--from-camera {camera_file}: a {name} camera is not a {kind}")
        if (model.width, model.height) != (w, h):
            if model.width * h != model.height * w:
                raise CamrangeError(
                    f"--from-camera {camera_file}: camera is {model.width}x{model.height}, "
                    f"image {w}x{h}{turned}"
                )
            model = model.scaled(w, h)
        return model, img
    try:
        if kind == "fisheye":
            return Fisheye.from_fov(projection, fov_deg, w, h), img
        return pinhole_from_fov(fov_deg, None, w, h), img
    except ValueError as exc:  # a field of view whose focal length no camera has (1e-9 deg: 3.7e12 px)
        raise CamrangeError(f"--from-fov-deg {fov_deg:g} on a {w}x{h} image: {exc}") from None


def _target(
    kind: ImageFormat,
    projection: FisheyeProjection,
    fov_deg: float,
    size: tuple[int, int] | None,
    layout: CubeFileLayout,
    src: CameraModel,
) -> CameraModel:
    """The output camera; *fov_deg* is checked (:func:`_fov_deg`), *size* None derives it from *src*."""
    f = float(src.fx)  # px per radian at the input's centre
    if kind == "equirect":
        if size is None:
            _, h = _default_size(2.0 * math.pi * f, math.pi * f, "an equirectangular panorama")
            size = (2 * h, h)  # the height rounded once: exactly 2:1
        w, h = size
        if w != 2 * h:
            raise CamrangeError(f"--size: an equirectangular image must be 2:1, got {w}x{h}")
        return Equirectangular(w, h)
    if kind == "cube":
        cells = (4, 3) if layout == "dice" else (6, 1)
        if size is None:
            face = 2.0 * f * math.tan(math.radians(fov_deg) / 2.0)
            what = f"a {layout} cube map of {fov_deg:g}-degree faces"
            w, _ = _default_size(cells[0] * face, cells[1] * face, what)
            return CubeMap(w // cells[0], fov_deg)
        w, h = size
        if w == h:  # a single number: the face side
            return CubeMap(w, fov_deg)
        if w * cells[1] != h * cells[0] or h % cells[1]:
            raise CamrangeError(f"--size {w}x{h} is not a {layout} cube map ({cells[0]}:{cells[1]} faces)")
        return CubeMap(h // cells[1], fov_deg)
    if kind == "fisheye":
        if size is None:
            s = 2.0 * f * float(radius_of_angle(projection, np.radians(fov_deg) / 2.0))
            size = _default_size(s, s, f"a {fov_deg:g}-degree {projection} fisheye")
        return Fisheye.from_fov(projection, fov_deg, *size)
    if size is None:
        s = 2.0 * f * math.tan(math.radians(fov_deg) / 2.0)
        size = _default_size(s, s, f"a {fov_deg:g}-degree perspective view")
    return pinhole_from_fov(fov_deg, None, *size)


def _view_pose(
    camera_out: Path | None,
    height_m: float | None,
    from_: str,
    to: str,
    yaw_deg: float,
    pitch_deg: float,
    roll_deg: float,
) -> Pose | None:
    """The output view's pose for ``--camera-out``, checked before any work; None without it.

    A level panorama's frame is the ground frame turned upright (x right, y down,
    z forward at heading 0), so a view at (yaw, pitch, roll) in it is a camera
    with ``Pose(height_m, pitch, roll, yaw)``: ``Pose.rotation`` equals the
    frame change times :func:`~camrange.omni.project.view_rotation` (tested).
    """
    if camera_out is None:
        if height_m is not None:
            raise CamrangeError("--height-m is for --camera-out")
        return None
    if from_ != "equirect":
        raise CamrangeError(
            "--camera-out needs --from equirect: a level panorama is what gives the view its pose"
        )
    if to == "cube":
        raise CamrangeError(
            "--camera-out: a cube map is six cameras; convert each face with --to perspective"
        )
    if height_m is None:
        raise CamrangeError("--camera-out needs --height-m (the camera's height above the ground)")
    try:
        return Pose(height_m, pitch_deg, roll_deg, yaw_deg)
    except ValueError as exc:
        raise CamrangeError(f"--camera-out: {exc}") from None


#: Image formats whose OpenCV writers hold 8 bits a channel (a 16-bit image saturates to 255).
_EIGHT_BIT_SUFFIXES = frozenset({".jpg", ".jpeg", ".jpe", ".bmp", ".dib", ".webp"})


def _write(path: Path, img: np.ndarray) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        ok = cv2.imwrite(str(path), img)
    except (OSError, cv2.error) as exc:
        reason = getattr(exc, "strerror", None) or "OpenCV refused"
        raise CamrangeError(f"cannot write {path}: {reason}") from None
    if not ok:
        raise CamrangeError(f"cannot write {path} (unwritable, or the format cannot hold {img.dtype} pixels)")


def convert(
    image: Annotated[Path, typer.Argument(help="Input image (or label mask with --mask).")],
    output: Annotated[Path, typer.Option("--output", "-o", help="Output image file.")],
    from_: Annotated[ImageFormat, typer.Option("--from", help="What the input is.")] = "equirect",
    to: Annotated[ImageFormat, typer.Option("--to", help="What to make.")] = "fisheye",
    projection: Annotated[
        FisheyeProjection, typer.Option(help="Fisheye projection of the output (--to fisheye).")
    ] = "equidistant",
    fov_deg: Annotated[
        float | None,
        typer.Option(help="Output field of view (deg): fisheye 180, perspective 90 (across), cube face 90."),
    ] = None,
    from_projection: Annotated[
        FisheyeProjection, typer.Option(help="Fisheye projection of the input (--from fisheye).")
    ] = "equidistant",
    from_fov_deg: Annotated[
        float | None, typer.Option(help="Input field of view (deg): fisheye 180, perspective 90, cube 90.")
    ] = None,
    from_camera: Annotated[
        Path | None,
        typer.Option(help="Camera file with the input's intrinsics (fisheye or perspective)."),
    ] = None,
    yaw_deg: Annotated[float, typer.Option(help="Yaw (deg), + right.")] = 0.0,
    pitch_deg: Annotated[float, typer.Option(help="Pitch (deg), + down (-90 looks at the zenith).")] = 0.0,
    roll_deg: Annotated[float, typer.Option(help="Roll (deg), + right side down.")] = 0.0,
    size: Annotated[str | None, typer.Option(help="Output size WxH (N = NxN; a cube face side).")] = None,
    layout: Annotated[CubeFileLayout, typer.Option(help="Cube-map layout of the output.")] = "dice",
    interpolation: Annotated[Interpolation, typer.Option(help="Resampling.")] = "bilinear",
    mask: Annotated[bool, typer.Option("--mask", help="The input is a label mask: nearest, fill 0.")] = False,
    fill: Annotated[float, typer.Option(help="Value of output pixels the input does not see.")] = 0.0,
    valid_out: Annotated[
        Path | None, typer.Option(help="Also write where the input sees the output (255) as an image.")
    ] = None,
    camera_out: Annotated[
        Path | None,
        typer.Option(
            "--camera-out",
            help="Also write the output's camera file (- for stdout), posed by the angles (--from "
            "equirect, a level panorama; needs --height-m): measure distances in the view.",
        ),
    ] = None,
    height_m: Annotated[
        float | None, typer.Option("--height-m", help="Camera height above the ground (m), for --camera-out.")
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print a JSON summary.")] = False,
) -> None:
    """Reproject IMAGE (equirect, fisheye, perspective, cube map) into another camera."""
    for option, value in (
        ("--fov-deg", fov_deg),
        ("--from-fov-deg", from_fov_deg),
        ("--yaw-deg", yaw_deg),
        ("--pitch-deg", pitch_deg),
        ("--roll-deg", roll_deg),
        ("--fill", fill),
    ):
        _finite(option, value)
    for option, value, kind in (("--from-fov-deg", from_fov_deg, from_), ("--fov-deg", fov_deg, to)):
        if kind == "equirect" and value is not None:  # said once; the conversion goes on
            typer.echo(
                f"camrange: warning: {option} has no effect: an equirect image sees the whole sphere",
                err=True,
            )
    src_fov = _fov_deg("--from-fov-deg", from_fov_deg, from_, from_projection)
    dst_fov = _fov_deg("--fov-deg", fov_deg, to, projection)
    size_wh = _parse_size(size)
    for option, path in (("--output", output), ("--valid-out", valid_out)):
        if path is not None:
            check_picture_path(option, path)
    check_stdout_without_json(
        "--camera-out", camera_out, json_, "leave out --json (the camera file is printed)"
    )
    if camera_out is not None:  # a folder was "d: Is a directory" after the conversion, its image written
        check_out_file("--camera-out", camera_out, "camera file", "view.json", stdout=True)
    check_outputs_spare_inputs(
        {"--output": output, "--valid-out": valid_out, "--camera-out": camera_out}, [image, from_camera]
    )
    pose = _view_pose(camera_out, height_m, from_, to, yaw_deg, pitch_deg, roll_deg)
    img, turned = _read_image(image)
    eight_bit = output.suffix.lower() in _EIGHT_BIT_SUFFIXES and img.dtype == np.uint16
    if eight_bit and mask:  # scaled label ids would be other labels
        raise CamrangeError(
            f"{output}: a {output.suffix} file holds 8 bits a channel, and this 16-bit mask's label ids "
            "cannot be scaled: write .png or .tif"
        )
    if eight_bit:
        typer.echo(
            f"camrange: warning: {output}: a {output.suffix} file holds 8 bits a channel; the 16-bit "
            "result is scaled to 8 bits (write .png or .tif to keep 16)",
            err=True,
        )
    try:
        src, src_img = _source(img, image, from_, from_projection, src_fov, from_camera, turned)
        dst = _target(to, projection, dst_fov, size_wh, layout, src)
    except ValueError as exc:  # a camera model refusing a value: one line
        raise CamrangeError(str(exc)) from None
    v = view_rotation(yaw_deg, pitch_deg, roll_deg)
    rotation = v.T if to == "equirect" and from_ != "equirect" else v  # the camera in the panorama
    fill_value = 0.0 if mask else fill
    kwargs: dict[str, Any] = {"interpolation": interpolation, "fill": fill_value, "mask": mask}
    if from_ == "equirect" and isinstance(dst, CubeMap):
        out = equirect_to_cube(
            src_img,
            dst.face_w,
            layout,
            face_fov_deg=dst.face_fov_deg,
            yaw_deg=yaw_deg,
            pitch_deg=pitch_deg,
            roll_deg=roll_deg,
            **kwargs,
        )
    else:
        out = remap(src_img, src, dst, rotation, **kwargs)
        if isinstance(dst, CubeMap):
            out = join_cube(split_cube(out, "strip"), layout, fill_value)
    assert isinstance(out, np.ndarray)
    if eight_bit:  # OpenCV would saturate 16-bit values to 255, not scale them
        out = np.round(out / 257.0).astype(np.uint8)
    _write(output, out)
    if camera_out is not None and pose is not None:
        assert not isinstance(dst, CubeMap)
        if is_dash(camera_out):  # standard output (refused with --json, whose summary goes there)
            echo_json(camera_to_dict(Camera(dst, pose)))
        else:
            save_camera(Camera(dst, pose), camera_out)
    valid = valid_mask(src, dst, rotation) if (json_ or valid_out is not None) else None
    if valid_out is not None and valid is not None:
        picture = valid.astype(np.uint8) * 255
        if isinstance(dst, CubeMap):
            picture = np.asarray(join_cube(split_cube(picture, "strip"), layout, 0))
        _write(valid_out, picture)
    if json_ and valid is not None:
        intrinsics = dataclasses.asdict(dst)  # type: ignore[call-overload]
        model = "cube" if isinstance(dst, CubeMap) else model_name(dst)  # camera-file names
        summary = dump_json(
            {
                "input": image,
                "output": output,
                "from": from_,
                "to": to,
                "size_wh": [int(out.shape[1]), int(out.shape[0])],
                "camera": {"model": model, "intrinsics": intrinsics},
                "layout": layout if to == "cube" else None,
                "yaw_deg": yaw_deg,
                "pitch_deg": pitch_deg,
                "roll_deg": roll_deg,
                "interpolation": "nearest" if mask else interpolation,
                "mask": mask,
                "valid_fraction": float(valid.mean()),
                "camera_out": camera_out,
            }
        )
        typer.echo(summary)  # a camera file on stdout is refused with --json, before any work
