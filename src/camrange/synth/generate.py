"""Random scenes and preset cameras for the ``synth`` and ``demo`` commands.

:func:`random_street` places objects (fences, pillars, people, ...) at random
distances and bearings so that each one is fully inside the image and no two
image boxes overlap: every object is then seen whole, which is what the
distance models assume. Everything is deterministic from the seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from camrange.camera import Camera, Equirectangular, Fisheye, FovLinear, Pose, pinhole_from_fov
from camrange.synth.scene import (
    CLASS_SIZES_M,
    Box,
    Corridor,
    Cylinder,
    Opening,
    SceneObject,
    Street,
    nearest_horizontal_distance_m,
)

__all__ = [
    "ALIGNED_WITH_VIEW",
    "CLASS_HEIGHT_SD_M",
    "PAPER_FOV_DEG",
    "SYNTH_CAMERAS",
    "class_priors_m",
    "make_object",
    "object_image_box",
    "preset_camera",
    "random_corridor",
    "random_street",
    "with_class_priors",
]

#: The navigation-aid paper's measured fields of view (horizontal, vertical), deg (Tables 2-3).
PAPER_FOV_DEG = (49.61, 53.07)

#: Classes placed square to the camera's heading (a fence across the view, a car parked
#: along the street); the others turn to face the camera (yaw = bearing).
ALIGNED_WITH_VIEW: frozenset[str] = frozenset({"fence", "car"})

#: Spread (sd, m) of the rendered heights per class (people vary; fences and pillars are made to size).
CLASS_HEIGHT_SD_M: dict[str, float] = {"fence": 0.0, "pillar": 0.0, "person": 0.07, "car": 0.05, "box": 0.0}


def class_priors_m(classes: Sequence[str] = tuple(CLASS_SIZES_M)) -> dict[str, tuple[float, float]]:
    """Height priors ``name -> (mean_m, sd_m)`` of the generated objects, for ``Camera.class_heights_m``.

    The sd is the rendered spread (:data:`CLASS_HEIGHT_SD_M`) but at least 1 cm,
    so that a size estimate never claims to be exact.

    Examples
    --------
    >>> class_priors_m(["fence", "person"])
    {'fence': (0.86, 0.01), 'person': (1.7, 0.07)}
    """
    return {c: (CLASS_SIZES_M[c][2], max(CLASS_HEIGHT_SD_M.get(c, 0.0), 0.01)) for c in classes}


def with_class_priors(camera: Camera, classes: Sequence[str] = tuple(CLASS_SIZES_M)) -> Camera:
    """*camera* with the generated objects' height priors added where it has none of its own.

    Saved frames carry them in their camera document, so that any evaluation
    uses the heights the objects were rendered with.
    """
    priors = class_priors_m(classes)
    priors.update(camera.class_heights_m)
    return Camera(camera.model, camera.pose, camera.uncertainty, priors)


def _paper_pinhole() -> Camera:
    return Camera(pinhole_from_fov(*PAPER_FOV_DEG, 416, 416), Pose(1.2))


#: Preset cameras by the name ``--camera`` accepts (besides a camera file).
#: ``paper``: a 416 x 416 pinhole with the paper's FOVs at chest height (1.2 m, level);
#: ``paper-fov-linear``: the paper's angle-linear model (eq. 4-5) with the same FOVs;
#: ``pinhole-640``: 640 x 480, 60 deg horizontal, 1.5 m, pitched 3 deg down;
#: ``fisheye``: equidistant 180 deg, 800 x 800, 1.5 m, level;
#: ``equirect``: 1024 x 512 panorama at 1.5 m.
SYNTH_CAMERAS: dict[str, Camera] = {
    "paper": _paper_pinhole(),
    "paper-fov-linear": Camera(FovLinear(*PAPER_FOV_DEG, 416, 416), Pose(1.2)),
    "pinhole-640": Camera(pinhole_from_fov(60.0, None, 640, 480), Pose(1.5, pitch_deg=3.0)),
    "fisheye": Camera(Fisheye.from_fov("equidistant", 180.0, 800, 800), Pose(1.5)),
    "equirect": Camera(Equirectangular(1024, 512), Pose(1.5)),
}


def preset_camera(name: str) -> Camera:
    """The preset camera *name* (see :data:`SYNTH_CAMERAS`); ``KeyError`` if unknown."""
    return SYNTH_CAMERAS[name]


def _outline_m(obj: SceneObject) -> np.ndarray:
    """World points whose projections bound the object's silhouette, shape (M, 3)."""
    if isinstance(obj, Box):
        corners = obj.corners_m()
        # edge midpoints too, so that strongly distorting lenses see the bulge of an edge
        pairs = [(i, j) for i in range(8) for j in range(i + 1, 8)]
        return np.concatenate([corners, np.array([(corners[i] + corners[j]) / 2 for i, j in pairs])])
    ang = np.linspace(0.0, 2.0 * math.pi, 33)[:-1]
    ring = np.stack(
        [obj.center_m[0] + obj.radius_m * np.cos(ang), obj.center_m[1] + obj.radius_m * np.sin(ang)], 1
    )
    return np.concatenate([np.column_stack([ring, np.full(len(ring), z)]) for z in (obj.base_m, obj.top_m)])


def object_image_box(
    obj: SceneObject, camera: Camera, position_m: tuple[float, float] = (0.0, 0.0)
) -> np.ndarray:
    """Pixel box of an object's projected outline (camera-model pixel convention).

    Parameters
    ----------
    obj : Box or Cylinder
    camera : Camera
    position_m : (float, float)
        Camera ground position (m).

    Returns
    -------
    numpy.ndarray, shape (4,)
        ``(u_min, v_min, u_max, v_max)`` of the projected outline points
        (pixel centres at integers); NaN if any point does not project
        (behind a pinhole camera, outside a fisheye's field of view).
    """
    o = np.array([position_m[0], position_m[1], camera.pose.height_m])
    cam_pts = (_outline_m(obj) - o) @ camera.pose.rotation  # world -> camera: R^T p
    uv = camera.model.project(cam_pts)
    if not np.isfinite(uv).all():
        return np.full(4, np.nan)
    return np.array([uv[:, 0].min(), uv[:, 1].min(), uv[:, 0].max(), uv[:, 1].max()])


def make_object(cls_name: str, centre: tuple[float, float], yaw_deg: float, height_m: float) -> SceneObject:
    """An object of class *cls_name* with the typical footprint of :data:`CLASS_SIZES_M` and *height_m*.

    Pillars are cylinders, every other class an upright box turned by *yaw_deg*.
    """
    w, d, _ = CLASS_SIZES_M[cls_name]
    if cls_name == "pillar":
        return Cylinder(centre, w / 2, height_m, class_name=cls_name)
    return Box(centre, (w, d, height_m), yaw_deg=yaw_deg, class_name=cls_name)


def random_street(
    camera: Camera,
    *,
    seed: int = 0,
    objects: int = 8,
    distance_range_m: tuple[float, float] = (2.0, 20.0),
    classes: Sequence[str] = ("fence", "pillar", "person"),
    position_m: tuple[float, float] = (0.0, 0.0),
    margin_px: float = 3.0,
    attempts: int = 400,
) -> Street:
    """A street with up to *objects* whole, unoccluded objects in the camera's view.

    Each object's nearest footprint point lies at a distance drawn uniformly
    from *distance_range_m* (roughly; a candidate whose exact nearest-point
    distance falls outside the range is dropped), at a bearing drawn across
    the view; people, pillars and boxes face the camera (yaw = bearing),
    fences and cars stand square to its heading (:data:`ALIGNED_WITH_VIEW`).
    A candidate is kept only if its projected outline lies inside the image by
    *margin_px* and its box does not overlap a kept one; after *attempts* tries the street has fewer objects.

    Parameters
    ----------
    camera : Camera
    seed : int
    objects : int
        Number of objects wanted, >= 0.
    distance_range_m : (float, float)
        Nearest-point horizontal distances (m), ``0 < lo <= hi``.
    classes : sequence of str
        Classes drawn in turn (keys of :data:`CLASS_SIZES_M`), at least one.
    position_m : (float, float)
        Camera ground position (m).
    margin_px : float
        Clearance to the image border and between boxes (px).
    attempts : int
        Candidate draws in total.

    Returns
    -------
    Street

    Examples
    --------
    >>> from camrange.synth.generate import SYNTH_CAMERAS
    >>> len(random_street(SYNTH_CAMERAS["paper"], seed=1, objects=4).objects)
    4
    """
    lo, hi = distance_range_m
    if not (0 < lo <= hi) or not np.isfinite(hi):
        raise ValueError(f"distance_range_m must be 0 < lo <= hi, got {distance_range_m}")
    if objects < 0:
        raise ValueError(f"objects must be >= 0, got {objects}")
    if not classes:
        raise ValueError(f"classes must name at least one class; known: {', '.join(CLASS_SIZES_M)}")
    for c in classes:
        if c not in CLASS_SIZES_M:
            raise ValueError(f"unknown class {c!r}; known: {', '.join(CLASS_SIZES_M)}")
    rng = np.random.default_rng(seed)
    hfov = camera.field_of_view_deg()[0]
    half = min(hfov, 350.0) / 2.0
    kept: list[SceneObject] = []
    boxes: list[np.ndarray] = []
    w_img, h_img = camera.width, camera.height
    for _ in range(attempts):
        if len(kept) >= objects:
            break
        cls_name = classes[len(kept) % len(classes)]
        dist = rng.uniform(lo, hi)
        bearing = rng.uniform(-half, half)
        height = CLASS_SIZES_M[cls_name][2] + CLASS_HEIGHT_SD_M.get(cls_name, 0.0) * rng.standard_normal()
        depth = CLASS_SIZES_M[cls_name][1]
        heading = camera.pose.yaw_deg + bearing
        along = dist + depth / 2
        b = math.radians(heading)
        centre = (position_m[0] + along * math.sin(b), position_m[1] + along * math.cos(b))
        yaw = camera.pose.yaw_deg if cls_name in ALIGNED_WITH_VIEW else heading
        obj = make_object(cls_name, centre, yaw, max(height, 0.1))
        if not lo <= nearest_horizontal_distance_m(obj, position_m)[0] <= hi:
            continue
        box = object_image_box(obj, camera, position_m)
        if not np.isfinite(box).all():
            continue
        if (
            box[0] < margin_px
            or box[1] < margin_px
            or box[2] > w_img - 1 - margin_px
            or box[3] > h_img - 1 - margin_px
        ):
            continue
        grown = box + np.array([-margin_px, -margin_px, margin_px, margin_px])
        if any(
            grown[0] < b2[2] and b2[0] < grown[2] and grown[1] < b2[3] and b2[1] < grown[3] for b2 in boxes
        ):
            continue
        kept.append(obj)
        boxes.append(box)
    return Street(tuple(kept))


_DOOR_WIDTH_M = 0.9
_WINDOW_WIDTH_M = 1.0


def random_corridor(
    *,
    seed: int = 0,
    width_m: float = 2.0,
    height_m: float = 3.0,
    length_m: float = 20.0,
    doors: int = 4,
    windows: int = 2,
    objects: int = 0,
    position_m: tuple[float, float] = (0.0, 0.0),
) -> Corridor:
    """A corridor with doors on the side walls, windows and optional people.

    Doors (0.9 x 2.0 m, or the corridor height if lower) alternate between
    the left and right walls at random, non-overlapping positions; windows
    (1.0 x 1.0 m, sill at 1.0 m where the corridor is high enough) go on the
    side walls too; people stand on the floor away from the walls and at
    least 1 m from the camera position *position_m*.

    Raises
    ------
    ValueError
        A size that is not positive and finite, or side walls too short for
        the doors or windows asked for (naming the parameter).

    Examples
    --------
    >>> c = random_corridor(seed=0, doors=2, windows=1)
    >>> len(c.doors), len(c.windows), c.width_m
    (2, 1, 2.0)
    >>> random_corridor(length_m=1.0, doors=1)
    Traceback (most recent call last):
    ...
    ValueError: length_m must be at least 1.1 m for doors (0.9 m wide, 0.1 m from each end), got 1
    """
    for name, value in (("width_m", width_m), ("height_m", height_m), ("length_m", length_m)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive, finite length in metres, got {value:g}")
    for kind, count, w in (("doors", doors, _DOOR_WIDTH_M), ("windows", windows, _WINDOW_WIDTH_M)):
        if count > 0 and length_m < w + 0.2:
            raise ValueError(
                f"length_m must be at least {w + 0.2:g} m for {kind} ({w:g} m wide, 0.1 m from each end), "
                f"got {length_m:g}"
            )
    rng = np.random.default_rng(seed)
    door_h = min(2.0, height_m * 0.9)
    win_h = min(1.0, height_m * 0.4)
    sill = min(1.0, height_m - win_h - 0.05 * height_m)
    used: dict[str, list[tuple[float, float]]] = {"left": [], "right": []}
    placed: list[tuple[str, Opening]] = []
    for kind, count, w, h, bottom in (
        ("door", doors, _DOOR_WIDTH_M, door_h, 0.0),
        ("window", windows, _WINDOW_WIDTH_M, win_h, sill),
    ):
        for k in range(count):
            wall = ("left", "right")[k % 2]
            for _ in range(100):
                off = rng.uniform(-length_m / 2 + w / 2 + 0.1, length_m / 2 - w / 2 - 0.1)
                if all(abs(off - o) > (w + ow) / 2 + 0.2 for o, ow in used[wall]):
                    used[wall].append((off, w))
                    placed.append((kind, Opening(wall, off, w, h, bottom)))  # type: ignore[arg-type]
                    break
    people: list[SceneObject] = []
    pw, pd, ph = CLASS_SIZES_M["person"]
    for _ in range(objects * 50):
        if len(people) >= objects:
            break
        x = rng.uniform(-width_m / 2 + 0.4, width_m / 2 - 0.4) if width_m > 0.8 else 0.0
        y = rng.uniform(-length_m / 2 + 1.0, length_m / 2 - 1.0) if length_m > 2.0 else 0.0
        if math.hypot(x - position_m[0], y - position_m[1]) < 1.0:
            continue
        people.append(Box((x, y), (pw, pd, min(ph, height_m * 0.95)), class_name="person"))
    return Corridor(
        width_m,
        height_m,
        length_m,
        doors=tuple(o for k, o in placed if k == "door"),
        windows=tuple(o for k, o in placed if k == "window"),
        objects=tuple(people),
    )
