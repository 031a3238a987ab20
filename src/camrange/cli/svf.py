"""``camrange svf``: sky view factor, gap fractions and openness of a hemispherical image.

The sky comes from a mask (``--mask``: a label image of
:data:`camrange.semantic.LABEL_IDS` ids, the classes of ``--sky`` counting as
sky, or a binary 0/255 image, 255 = sky; ``--mask-kind`` says which when the
values cannot, as for a binary mask saved as 0/1) or from classifying the photo IMAGE
(``--channel``, ``--gamma``, ``--threshold``, as hemispheR does). The image
circle is ``--circle X Y R`` (camrange pixel coordinates: column, row from the
top-left pixel centre), or found in the photo, or the non-void region of a
label mask, or the centred inscribed circle. ``--json`` prints one document
with the keys of :class:`camrange.omni.svf.SvfResult` plus ``image``, ``mask``,
``mask_kind`` (how the mask was read: ``labels`` or ``binary``), ``sky``,
``channel``, ``gamma`` and ``threshold``. IMAGE may be a folder of
photos: one CSV row per photo (:data:`FOLDER_COLUMNS`), or with ``--json``
one document per line, written as each photo is done.

A mask with other values (neither label ids nor binary), an empty ``--sky``,
and a ``--picture``/``--polar-picture`` path that is a folder or has an
extension OpenCV / matplotlib cannot write are errors before any work. Option
errors name the flag (``--ring-max-deg``, not the API's ``ring_max_deg``); a
folder's options are checked once, before the first photo. A mask of only 0
and 1 read as label ids (``--mask-kind auto``) is said in a warning line.

A photo is measured as stored, in the camera's frame: an EXIF orientation that
turns it in a viewer is said in a warning line (once per orientation for a
folder), and a mask of the photo as a viewer shows it is told by its size.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import cv2
import numpy as np
import typer

from camrange import imagefiles
from camrange.cli._flags import named_as_flags
from camrange.cli._output import batch_end, dump_json, echo_json
from camrange.errors import CamrangeError
from camrange.omni._files import MaskKindChoice, read_mask
from camrange.omni.classify import Channel, classify_sky, find_circle
from camrange.omni.lens import ImageCircle, Lens, parse_lens
from camrange.omni.svf import (
    Binning,
    HemisphereGeometry,
    SvfMethod,
    SvfResult,
    check_svf_options,
    hemisphere_geometry,
    sky_view_factor,
)
from camrange.outputs import check_outputs_spare_inputs
from camrange.semantic import LABEL_IDS, label_mask
from camrange.viz.files import check_figure_path, check_picture_path, write_picture

__all__ = ["read_sky_mask", "svf", "svf_report"]

OBSERVED_WARN = 0.99  # below: warn that the border cuts the circle (a whole one is 0.996+ at 50 px)
#: :func:`check_svf_options`'s arguments that are ``camrange svf`` flags.
_OPTION_ARGS = ("rings", "sectors", "ring_max_deg", "azimuth_origin_deg")


def _read(path: Path, what: str) -> tuple[np.ndarray, int]:
    """The pixels of photo *path* as stored, without alpha, 16-bit scaled to 8-bit, and its EXIF orientation.

    Masks: :func:`read_mask`. The pixels are not turned by the orientation
    (:func:`_warn_if_turned`).
    """
    # read once: a FIFO too
    img, orientation = imagefiles.read_image_file(path, what, cv2.IMREAD_UNCHANGED, upright=False)
    if img.dtype == np.uint16:
        img = (img / 257.0).round().astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[..., :3]
    return img, orientation


def _warn_if_turned(path: Path, orientation: int, said: set[int] | None) -> None:
    """One warning line for a photo whose EXIF orientation turns it in a viewer (once per value in *said*).

    The orientation is a JPEG's or a PNG's (:func:`camrange.imagefiles.stored_orientation`;
    OpenCV turns a TIFF itself, and a WebP's is not read). A hemispherical
    photo is measured in the camera's frame, its pixels as stored: the camera
    is aligned (its top to north, say) in that frame, and the orientation
    sensor of a camera pointed at the zenith records a turn at random. A
    viewer shows the photo turned or mirrored, so a circle or mask taken from
    the shown image would not fit.
    """
    if orientation == 1 or (said is not None and orientation in said):
        return
    others = ""
    if said is not None:
        said.add(orientation)
        others = " (said once for the folder's photos of this orientation)"
    shown = _SHOWN.get(orientation, "turned")
    typer.echo(
        f"camrange: warning: photo {path} has EXIF orientation {orientation}: a viewer shows it {shown}, and "
        "svf reads its pixels as stored (the camera's frame): --circle, the mask and the azimuths are taken "
        f"in that frame{others}",
        err=True,
    )


#: How a viewer shows a photo of each EXIF orientation but 1 (2 and 4 are mirrors, 5 and 7 both).
_SHOWN = {
    2: "mirrored",
    3: "turned",
    4: "mirrored",
    5: "turned and mirrored",
    6: "turned",
    7: "turned and mirrored",
    8: "turned",
}


def _check_sky(sky: list[str]) -> None:
    """Raise :class:`CamrangeError` unless *sky* names one or more classes of :data:`LABEL_IDS`."""
    if not sky:
        raise CamrangeError("--sky: give one or more label classes, e.g. sky or sky,ceiling,window,door")
    unknown = [name for name in sky if name not in LABEL_IDS]
    if unknown:
        raise CamrangeError(f"--sky: unknown label {unknown[0]!r}; known: {', '.join(LABEL_IDS)}")


def read_sky_mask(
    path: Path, sky: list[str], mask_kind: MaskKindChoice = "auto"
) -> tuple[np.ndarray, np.ndarray | None]:
    """Read a sky mask file.

    Parameters
    ----------
    path : Path
        Single-channel PNG (a 3-channel file with equal channels is accepted):
        either binary (values only 0 and 255, or 0 and 65535 in a 16-bit
        file; the high value = sky) or label ids (values of :data:`LABEL_IDS`,
        0-7, in 8 or 16 bits), as :func:`camrange.omni._files.read_mask` checks
        it for ``camrange layout --mask`` too.
    sky : list of str
        Classes counted as sky in a label image (one or more).
    mask_kind : {"auto", "labels", "binary"}
        ``auto`` tells binary from label ids by the values; ``binary`` reads
        every non-zero value as sky (a 0/1 mask, which ``auto`` reads as label
        ids 0 void and 1 sky, with a warning line on stderr).

    Returns
    -------
    sky_mask : numpy.ndarray, shape (H, W), bool
    labels : numpy.ndarray or None
        The label image (None for a binary mask), for finding the circle.

    Raises
    ------
    CamrangeError
        Unreadable file, a colour image, values that are neither label ids nor
        binary (listing those found), no or unknown class names.
    """
    _check_sky(sky)
    img, kind = read_mask(path, mask_kind)  # the check camrange layout --mask makes too
    if kind == "binary":
        return img != 0, None
    if mask_kind == "auto" and img.max() == 1 and not img.all():  # 0/1: label ids, or a binary mask?
        typer.echo(
            f"camrange: warning: mask {path} holds only the values 0 and 1: read as label ids "
            "(0 void, 1 sky); if it is a binary mask (1 = sky), give --mask-kind binary",
            err=True,
        )
    labels = img.astype(np.uint8)
    return label_mask(labels, sky), labels


def _circle_of_labels(labels: np.ndarray) -> ImageCircle:
    """The non-void region of a label mask, as an image circle."""
    return find_circle(np.where(labels > 0, 255, 0).astype(np.uint8), black_level=0.0)


def _lens_and_threshold(
    lens: str, max_zenith_deg: float, gamma: float, threshold: str
) -> tuple[Lens, str | float]:
    """The checked ``--lens`` (with ``--max-zenith-deg``, ``--gamma``) and ``--threshold``."""
    for name, value in (("--max-zenith-deg", max_zenith_deg), ("--gamma", gamma)):
        if not math.isfinite(value):
            raise CamrangeError(f"{name} must be a finite number, got {value}")
    if gamma <= 0:  # classify_sky's check, made once for a folder
        raise CamrangeError(f"--gamma must be a positive number, got {gamma}")
    with named_as_flags("max_zenith_deg"):
        the_lens = parse_lens(lens, max_zenith_deg)
    th = threshold.strip().lower()
    if th == "otsu":
        return the_lens, th
    try:
        value = float(th)
    except ValueError:
        raise CamrangeError(f"--threshold must be 'otsu' or a grey level, got {threshold!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 255.0):
        raise CamrangeError(f"--threshold must be 'otsu' or a grey level in [0, 255], got {threshold!r}")
    return the_lens, value


def _given_circle(circle: tuple[float, float, float] | None) -> ImageCircle | None:
    """The checked ``--circle``, if given."""
    if circle is None:
        return None
    with named_as_flags("circle"):
        return ImageCircle(*circle)


def _check_options(lens: Lens, *args: Any) -> None:
    """:func:`check_svf_options` of *lens* and *args* (its other arguments), the messages naming the flags."""
    with named_as_flags(*_OPTION_ARGS):
        check_svf_options(lens, *args)


def _warn_if_cut(result: SvfResult, path: Path | None = None) -> None:
    """One warning line when the image border cuts the image circle (a folder's names the photo)."""
    if result.observed_fraction < OBSERVED_WARN:
        typer.echo(
            f"camrange: warning: {f'{path}: ' if path is not None else ''}the image border cuts the "
            f"image circle: {100 * result.observed_fraction:.0f} % of its view above the horizon is on "
            "the image (cosine-weighted); the cosine and solid-angle SVF count the rest as obstructed",
            err=True,
        )


def svf_report(
    image_path: Path | None,
    mask_path: Path | None = None,
    sky: tuple[str, ...] = ("sky",),
    mask_kind: MaskKindChoice = "auto",
    lens: str = "equidistant",
    circle: tuple[float, float, float] | None = None,
    max_zenith_deg: float = 90.0,
    method: SvfMethod = "cosine",
    rings: int = 7,
    sectors: int = 8,
    ring_max_deg: float | None = None,
    binning: Binning = "exact",
    azimuth_origin_deg: float = 0.0,
    azimuth_clockwise: bool = False,
    channel: Channel = "blue",
    gamma: float = 2.2,
    threshold: str = "otsu",
    geometry_of: Callable[[tuple[int, int], ImageCircle, Lens], HemisphereGeometry] | None = None,
    orientations_said: set[int] | None = None,
) -> tuple[dict[str, Any], SvfResult, np.ndarray, np.ndarray | None]:
    """Compute what ``camrange svf`` prints.

    *geometry_of*, :func:`hemisphere_geometry` behind a cache kept across calls
    (a folder's photos), reuses the per-pixel geometry of images that share
    their size, circle and lens: most of the work for a photo. *mask_kind*
    is how *mask_path* is read (:func:`read_sky_mask`). A photo with an EXIF
    orientation other than 1 is said in a warning line (:func:`_warn_if_turned`),
    once per orientation across the calls that share *orientations_said*.

    Returns
    -------
    doc : dict
        The JSON document.
    result : SvfResult
    sky_mask : numpy.ndarray, shape (H, W), bool
    image : numpy.ndarray or None
        The photo (for pictures).

    Raises
    ------
    CamrangeError
        For every bad input (unreadable files, sizes differing, NaN or
        out-of-range parameters, a circle centre off the image).
    """
    if image_path is None and mask_path is None:
        raise CamrangeError("give an IMAGE to classify, or --mask MASK")
    the_lens, th = _lens_and_threshold(lens, max_zenith_deg, gamma, threshold)
    # before any file is read
    _check_options(the_lens, method, rings, sectors, ring_max_deg, binning, azimuth_origin_deg)
    given = _given_circle(circle)
    if mask_path is not None:
        _check_sky(list(sky))
    image, orientation = _read(image_path, "image") if image_path is not None else (None, 1)
    if image_path is not None:
        _warn_if_turned(image_path, orientation, orientations_said)

    threshold_used: float | None = None
    if mask_path is not None:
        sky_mask, labels = read_sky_mask(mask_path, list(sky), mask_kind)
        if image is not None and image.shape[:2] != sky_mask.shape:
            shown = (
                f" (the photo as stored; a viewer shows it {image.shape[0]}x{image.shape[1]}, turned by "
                "its EXIF orientation: label the stored pixels)"
                if orientation >= 5 and image.shape[:2] == sky_mask.shape[::-1]
                else ""
            )
            raise CamrangeError(
                f"mask {mask_path} is {sky_mask.shape[1]}x{sky_mask.shape[0]} but the image is "
                f"{image.shape[1]}x{image.shape[0]}{shown}: they must be the same size"
            )
        h, w = sky_mask.shape
        if given is not None:
            the_circle = given
        elif image is not None:
            the_circle = find_circle(image)
        elif labels is not None and not labels.any():  # all 0: void labels, or binary without sky
            raise CamrangeError(
                f"mask {mask_path} is all 0: as label ids it is all void, with no image circle to find; "
                "if it is a binary mask without sky (SVF 0), give --mask-kind binary or its circle, "
                "e.g. the inscribed one: "
                f"--circle {(w - 1) / 2:g} {(h - 1) / 2:g} {min(w, h) / 2:g}"
            )
        elif labels is not None and np.any(labels == LABEL_IDS["void"]):
            try:
                the_circle = _circle_of_labels(labels)
            except CamrangeError as exc:  # say which file
                raise CamrangeError(f"mask {mask_path}: {exc}") from None
        else:
            the_circle = ImageCircle((w - 1) / 2.0, (h - 1) / 2.0, min(w, h) / 2.0)
        with named_as_flags(*(("circle",) if given is not None else ())):
            the_circle.check_in_image(w, h)
    else:
        assert image is not None
        if given is not None:
            with named_as_flags("circle"):
                given.check_in_image(image.shape[1], image.shape[0])
        classified = classify_sky(image, channel, gamma, th, given)  # type: ignore[arg-type]
        sky_mask, the_circle, threshold_used = classified.sky_mask, classified.circle, classified.threshold

    geometry = geometry_of(sky_mask.shape, the_circle, the_lens) if geometry_of is not None else None
    result = sky_view_factor(
        sky_mask,
        the_lens,
        the_circle,
        method,
        rings,
        sectors,
        ring_max_deg,
        binning,
        azimuth_origin_deg,
        azimuth_clockwise,
        geometry=geometry,
    )
    doc = {
        "image": image_path,
        "mask": mask_path,
        "mask_kind": None if mask_path is None else ("binary" if labels is None else "labels"),
        "sky": list(sky) if mask_path is not None else None,
        "channel": channel if mask_path is None else None,
        "gamma": gamma if mask_path is None else None,
        "threshold": threshold_used,
        **result.to_dict(),
    }
    return doc, result, sky_mask, image


def svf(
    image: Annotated[
        Path | None,
        typer.Argument(
            help="Hemispherical photo (classified unless --mask is given), or a folder of them.",
        ),
    ] = None,
    mask: Annotated[
        Path | None,
        typer.Option("--mask", help="Sky mask: label ids (camrange.semantic) or binary 0/255."),
    ] = None,
    mask_kind: Annotated[
        MaskKindChoice,
        typer.Option(
            "--mask-kind",
            help="How --mask is read: auto (0/255 binary, else label ids), labels, binary (non-zero = sky).",
        ),
    ] = "auto",
    sky: Annotated[
        str, typer.Option("--sky", help="Label classes counted as sky; sky,ceiling,window,door = VSVF.")
    ] = "sky",
    lens: Annotated[
        str,
        typer.Option(
            "--lens",
            help="equidistant, equisolid, stereographic, orthographic, poly:a1,a2,... "
            "or fc-e8 / nikkor-10.5 / sigma-4.5.",
        ),
    ] = "equidistant",
    circle: Annotated[
        tuple[float, float, float] | None,
        typer.Option("--circle", help="Image circle X Y R (px; column, row of the centre and radius)."),
    ] = None,
    max_zenith_deg: Annotated[
        float, typer.Option("--max-zenith-deg", help="Zenith angle at the circle edge (deg).")
    ] = 90.0,
    method: Annotated[SvfMethod, typer.Option("--method", help="Headline SVF (all reported).")] = "cosine",
    rings: Annotated[int, typer.Option("--rings", help="Zenith rings (also Steyn's annuli).")] = 7,
    sectors: Annotated[int, typer.Option("--sectors", help="Azimuth sectors.")] = 8,
    ring_max_deg: Annotated[
        float | None, typer.Option("--ring-max-deg", help="Outer zenith of the rings (deg).")
    ] = None,
    binning: Annotated[
        Binning, typer.Option("--binning", help="exact, or hemispher (rounded radii, as hemispheR).")
    ] = "exact",
    azimuth_origin_deg: Annotated[
        float, typer.Option("--azimuth-origin-deg", help="Sector 0 start: 0 right, 90 top (deg).")
    ] = 0.0,
    azimuth_clockwise: Annotated[
        bool, typer.Option("--azimuth-clockwise", help="Sectors run clockwise as displayed.")
    ] = False,
    channel: Annotated[Channel, typer.Option("--channel", help="Channel classified.")] = "blue",
    gamma: Annotated[float, typer.Option("--gamma", help="Gamma to back-correct (1 = none).")] = 2.2,
    threshold: Annotated[str, typer.Option("--threshold", help="otsu, or a grey level 0-255.")] = "otsu",
    picture: Annotated[
        Path | None, typer.Option("--picture", help="Write the classified fisheye with the grid (PNG).")
    ] = None,
    polar_picture: Annotated[
        Path | None, typer.Option("--polar-picture", help="Write a polar plot of sky per sector.")
    ] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON document.")] = False,
) -> None:
    """Sky view factor of a hemispherical (upward fisheye) image, with gap fractions and openness."""
    options: dict[str, Any] = {
        "sky": tuple(s.strip() for s in sky.split(",") if s.strip()),
        "mask_kind": mask_kind,
        "lens": lens,
        "circle": circle,
        "max_zenith_deg": max_zenith_deg,
        "method": method,
        "rings": rings,
        "sectors": sectors,
        "ring_max_deg": ring_max_deg,
        "binning": binning,
        "azimuth_origin_deg": azimuth_origin_deg,
        "azimuth_clockwise": azimuth_clockwise,
        "channel": channel,
        "gamma": gamma,
        "threshold": threshold,
    }
    if mask is None:  # flags that only say how a mask is read: said once, the run goes on
        for flag, changed in (("--mask-kind", mask_kind != "auto"), ("--sky", options["sky"] != ("sky",))):
            if changed:
                typer.echo(f"camrange: warning: {flag} has no effect without --mask", err=True)
    if image is not None and imagefiles.is_folder(image):  # under an unsearchable folder: no folder
        for flag, value in (("--mask", mask), ("--picture", picture), ("--polar-picture", polar_picture)):
            if value is not None:
                raise CamrangeError(f"{flag} is for one image, not a folder ({image})")
        raise typer.Exit(_svf_folder(image, options, json_out))
    if picture is not None:  # before the work: a bad extension or a folder is one line, not a lost result
        check_picture_path("--picture", picture)
    if polar_picture is not None:
        check_figure_path("--polar-picture", polar_picture, "the SVF polar plot")
    check_outputs_spare_inputs({"--picture": picture, "--polar-picture": polar_picture}, [image, mask])
    doc, result, sky_mask, img = svf_report(image, mask, **options)
    if doc["mask_kind"] == "binary" and options["sky"] != ("sky",):
        typer.echo(
            "camrange: warning: --sky has no effect on a binary mask (its non-zero pixels are sky)", err=True
        )
    if picture is not None:
        from camrange.viz.svf_plots import svf_picture

        pic = svf_picture(img, sky_mask, result, parse_lens(lens, max_zenith_deg))
        write_picture("--picture", picture, pic)
    if polar_picture is not None:
        from camrange.viz.svf_plots import polar_sky_plot

        polar_picture.parent.mkdir(parents=True, exist_ok=True)
        polar_sky_plot(result, polar_picture)
    _warn_if_cut(result)
    if json_out:
        echo_json(doc)
        return
    typer.echo(f"SVF ({result.method}): {result.svf:.4f}")
    typer.echo("  " + ", ".join(f"{k} {v:.4f}" for k, v in result.svf_by_method.items()))
    typer.echo(f"openness: {result.openness:.4f}; pixels {result.n_pixels} (sky {result.n_sky_pixels})")
    if doc["threshold"] is not None:
        typer.echo(f"threshold: {doc['threshold']:g} ({channel}, gamma {gamma:g})")
    c = result.circle
    typer.echo(f"circle: x {c.x_px:.1f} y {c.y_px:.1f} r {c.radius_px:.1f} px; lens {result.lens}")
    edges = result.sector_edges_deg
    head = " ".join(f"{edges[j]:>5.0f}-{edges[j + 1]:<4.0f}" for j in range(len(edges) - 1))
    typer.echo("ring_deg " + head)
    for i, row in enumerate(result.gap_fraction):
        lo, hi = result.ring_edges_deg[i], result.ring_edges_deg[i + 1]
        typer.echo(f"{lo:>3.0f}-{hi:<4.0f} " + " ".join(f"{v:>10.4f}" for v in row))


#: Columns of ``camrange svf FOLDER`` (CSV; ``--json`` prints each image's whole document).
FOLDER_COLUMNS: tuple[str, ...] = (
    "image",
    "method",
    "svf",
    *(f"svf_{m.replace('-', '_')}" for m in ("cosine", "solid-angle", "pixel", "steyn")),
    "openness",
    "observed_fraction",
    "threshold",
    "n_pixels",
    "n_sky_pixels",
    "circle_x_px",
    "circle_y_px",
    "circle_radius_px",
)


def _without_path(exc: CamrangeError, path: Path) -> str:
    """The message of *exc* without *path* in it: a skipped line names the photo once, first.

    ``cannot read image a/b.jpg: no such file`` becomes ``cannot read image: no such file``.
    """
    text = str(exc)
    for named in (f" {path}", f"{path}: "):  # after "image", or first
        if named in text:
            return text.replace(named, "", 1)
    return text


def _svf_folder(folder: Path, options: dict[str, Any], json_out: bool) -> int:
    """One row per image of *folder* on stdout, flushed as each is done; 1 if any image failed.

    *options* are :func:`svf_report`'s keywords. They are checked once, before
    the first image (:func:`check_svf_options`, ``--gamma``, ``--threshold``,
    ``--circle``), so that a bad ``--rings`` is one line and exit 2, not a
    failure per image. An image that cannot be read or measured
    is reported on stderr and skipped. Images of one size, circle and lens
    share their geometry.
    """
    import csv
    import sys

    from camrange.measure.sources import images_in

    paths = images_in(folder)
    the_lens, _ = _lens_and_threshold(
        options["lens"], options["max_zenith_deg"], options["gamma"], options["threshold"]
    )
    checked = ("method", "rings", "sectors", "ring_max_deg", "binning", "azimuth_origin_deg")
    _check_options(the_lens, *(options[name] for name in checked))
    _given_circle(options["circle"])
    writer = None if json_out else csv.DictWriter(sys.stdout, FOLDER_COLUMNS, lineterminator="\n")
    if writer is not None:
        writer.writeheader()
    geometry_of = functools.lru_cache(maxsize=1)(hemisphere_geometry)  # photos of one camera share it
    orientations_said: set[int] = set()  # a turned photo's warning: once per orientation
    failed = 0
    for path in paths:
        try:
            if not imagefiles.is_regular_file(path):  # a dangling link, a FIFO (never opened)
                raise CamrangeError(f"cannot read image {path}: {imagefiles.why_unreadable(path)}")
            doc, result, _, _ = svf_report(
                path, None, **options, geometry_of=geometry_of, orientations_said=orientations_said
            )
        except CamrangeError as exc:
            failed += 1
            typer.echo(f"camrange: skipped {path}: {_without_path(exc, path)}", err=True)  # as measure
            continue
        _warn_if_cut(result, path)
        if writer is None:
            typer.echo(dump_json(doc, indent=None))
        else:
            c = result.circle
            by = {f"svf_{k.replace('-', '_')}": v for k, v in result.svf_by_method.items()}
            writer.writerow(
                {"image": str(path), "method": result.method, "svf": result.svf, **by}
                | {"openness": result.openness, "observed_fraction": result.observed_fraction}
                | {
                    "threshold": doc["threshold"],
                    "n_pixels": result.n_pixels,
                    "n_sky_pixels": result.n_sky_pixels,
                }
                | {"circle_x_px": c.x_px, "circle_y_px": c.y_px, "circle_radius_px": c.radius_px}
            )
        sys.stdout.flush()
    return batch_end(len(paths) - failed, failed, "image", "measured")
