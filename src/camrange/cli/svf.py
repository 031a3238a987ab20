"""``camrange svf``: sky view factor, gap fractions and openness of a hemispherical image.

The sky comes from a mask (``--mask``: a label image of
:data:`camrange.semantic.LABEL_IDS` ids, the classes of ``--sky`` counting as
sky, or a binary 0/255 image, 255 = sky) or from classifying the photo IMAGE
(``--channel``, ``--gamma``, ``--threshold``, as hemispheR does). The image
circle is ``--circle X Y R`` (camrange pixel coordinates: column, row from the
top-left pixel centre), or found in the photo, or the non-void region of a
label mask, or the centred inscribed circle. ``--json`` prints one document
with the keys of :class:`camrange.omni.svf.SvfResult` plus ``image``, ``mask``,
``sky``, ``channel``, ``gamma`` and ``threshold``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import cv2
import numpy as np
import typer

from camrange.cli._output import echo_json
from camrange.errors import CamrangeError
from camrange.omni.classify import Channel, classify_sky, find_circle
from camrange.omni.lens import ImageCircle, parse_lens
from camrange.omni.svf import Binning, SvfMethod, SvfResult, sky_view_factor
from camrange.semantic import LABEL_IDS, label_mask

__all__ = ["read_sky_mask", "svf", "svf_report"]

OBSERVED_WARN = 0.99  # below: warn that the border cuts the circle (a whole one is 0.996+ at 50 px)


def _read(path: Path, what: str) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise CamrangeError(f"cannot read {what} {path} (missing or not an image)")
    if img.dtype == np.uint16:
        img = (img / 257.0).round().astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[..., :3]
    return img


def read_sky_mask(path: Path, sky: list[str]) -> tuple[np.ndarray, np.ndarray | None]:
    """Read a sky mask file.

    Parameters
    ----------
    path : Path
        Single-channel PNG (a 3-channel file with equal channels is accepted):
        either binary (values only 0 and 255; 255 = sky) or label ids.
    sky : list of str
        Classes counted as sky in a label image.

    Returns
    -------
    sky_mask : numpy.ndarray, shape (H, W), bool
    labels : numpy.ndarray or None
        The label image (None for a binary mask), for finding the circle.

    Raises
    ------
    CamrangeError
        Unreadable file, a colour image, unknown class names.
    """
    unknown = [name for name in sky if name not in LABEL_IDS]
    if unknown:
        raise CamrangeError(f"--sky: unknown label {unknown[0]!r}; known: {', '.join(LABEL_IDS)}")
    img = _read(path, "mask")
    if img.ndim == 3:
        if not (np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 0], img[..., 2])):
            raise CamrangeError(f"mask {path} must be single-channel (label ids or 0/255), not colour")
        img = img[..., 0]
    values = np.unique(img)
    if values.size and set(values.tolist()) <= {0, 255} and 255 in values:
        return img == 255, None
    try:
        return label_mask(img, sky), img
    except ValueError as exc:
        raise CamrangeError(f"--sky: {exc}") from None


def _circle_of_labels(labels: np.ndarray) -> ImageCircle:
    """The non-void region of a label mask, as an image circle."""
    return find_circle(np.where(labels > 0, 255, 0).astype(np.uint8), black_level=0.0)


def svf_report(
    image_path: Path | None,
    mask_path: Path | None = None,
    sky: tuple[str, ...] = ("sky",),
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
) -> tuple[dict[str, Any], SvfResult, np.ndarray, np.ndarray | None]:
    """Compute what ``camrange svf`` prints.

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
    for name, value in (("--max-zenith-deg", max_zenith_deg), ("--gamma", gamma)):
        if not math.isfinite(value):
            raise CamrangeError(f"{name} must be a finite number, got {value}")
    the_lens = parse_lens(lens, max_zenith_deg)
    image = _read(image_path, "image") if image_path is not None else None
    given = ImageCircle(*circle) if circle is not None else None
    th: str | float = threshold.strip().lower()
    if th != "otsu":
        try:
            th = float(th)
        except ValueError:
            raise CamrangeError(f"--threshold must be 'otsu' or a grey level, got {threshold!r}") from None

    threshold_used: float | None = None
    if mask_path is not None:
        sky_mask, labels = read_sky_mask(mask_path, list(sky))
        if image is not None and image.shape[:2] != sky_mask.shape:
            raise CamrangeError(
                f"mask {mask_path} is {sky_mask.shape[1]}x{sky_mask.shape[0]} but the image is "
                f"{image.shape[1]}x{image.shape[0]}: they must be the same size"
            )
        h, w = sky_mask.shape
        if given is not None:
            the_circle = given
        elif image is not None:
            the_circle = find_circle(image)
        elif labels is not None and np.any(labels == LABEL_IDS["void"]):
            the_circle = _circle_of_labels(labels)
        else:
            the_circle = ImageCircle((w - 1) / 2.0, (h - 1) / 2.0, min(w, h) / 2.0)
        the_circle.check_in_image(w, h)
    else:
        assert image is not None
        classified = classify_sky(image, channel, gamma, th, given)  # type: ignore[arg-type]
        sky_mask, the_circle, threshold_used = classified.sky_mask, classified.circle, classified.threshold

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
    )
    doc = {
        "image": image_path,
        "mask": mask_path,
        "sky": list(sky) if mask_path is not None else None,
        "channel": channel if mask_path is None else None,
        "gamma": gamma if mask_path is None else None,
        "threshold": threshold_used,
        **result.to_dict(),
    }
    return doc, result, sky_mask, image


def svf(
    image: Annotated[
        Path | None, typer.Argument(help="Hemispherical photo (classified unless --mask is given).")
    ] = None,
    mask: Annotated[
        Path | None, typer.Option("--mask", help="Sky mask: label ids (camrange.semantic) or binary 0/255.")
    ] = None,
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
    names = tuple(s.strip() for s in sky.split(",") if s.strip())
    doc, result, sky_mask, img = svf_report(
        image,
        mask,
        names,
        lens,
        circle,
        max_zenith_deg,
        method,
        rings,
        sectors,
        ring_max_deg,
        binning,
        azimuth_origin_deg,
        azimuth_clockwise,
        channel,
        gamma,
        threshold,
    )
    if picture is not None:
        from camrange.viz.svf_plots import svf_picture

        pic = svf_picture(img, sky_mask, result, parse_lens(lens, max_zenith_deg))
        if not cv2.imwrite(str(picture), pic):
            raise CamrangeError(f"cannot write picture {picture}")
    if polar_picture is not None:
        from camrange.viz.svf_plots import polar_sky_plot

        polar_sky_plot(result, polar_picture)
    if result.observed_fraction < OBSERVED_WARN:
        typer.echo(
            f"camrange: warning: the image border cuts the image circle: "
            f"{100 * result.observed_fraction:.0f} % of its view above the horizon is on the image "
            "(cosine-weighted); the cosine and solid-angle SVF count the rest as obstructed",
            err=True,
        )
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
