"""Synthetic scenes: upright boxes and cylinders on a ground plane, and corridors.

World frame = the ground frame of :mod:`camrange.camera.pose`: x right, y
forward, z up, metres, ground at ``z = 0``. Objects stand upright; their yaw
turns them about the vertical with the sense of :attr:`Pose.yaw_deg` (+
clockwise seen from above: a yaw of ``b`` points the object's local +y axis at
bearing ``b``).

Objects carry a class name; their surface colour is the class's key colour
(:data:`CLASS_KEYS_BGR`), a flat, saturated colour that the colour-key
detector (:mod:`camrange.detect.colour_keys`) looks for. Ground, walls, sky,
ceiling, doors and windows are kept unsaturated or far in hue from every key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = [
    "CLASS_KEYS_BGR",
    "CLASS_SIZES_M",
    "Box",
    "Corridor",
    "Cylinder",
    "Opening",
    "SceneObject",
    "Street",
    "WallName",
    "nearest_horizontal_distance_m",
]

#: Key colour (BGR, uint8) of each object class: saturated, hues >= 40 deg apart.
CLASS_KEYS_BGR: dict[str, tuple[int, int, int]] = {
    "fence": (40, 40, 220),  # red, hue 0 deg
    "car": (30, 200, 215),  # yellow, hue ~57 deg
    "pillar": (50, 190, 40),  # green, hue ~116 deg
    "box": (215, 60, 40),  # blue, hue ~233 deg
    "person": (200, 40, 195),  # magenta, hue ~302 deg
}

#: Typical sizes ``(width, depth, height)`` in metres used by the scene generators.
#: Fence: the navigation-aid paper's fences, 0.86 m high and 1.42 m wide
#: (nfd-monocular-distance, Tables 4-5 and eq. 12); pillar: a bollard-like
#: cylinder (diameter 0.3 m, 1.0 m high); person: a box 0.5 x 0.3 x 1.7 m;
#: car: 1.8 x 4.4 x 1.5 m.
CLASS_SIZES_M: dict[str, tuple[float, float, float]] = {
    "fence": (1.42, 0.05, 0.86),
    "pillar": (0.3, 0.3, 1.0),
    "person": (0.5, 0.3, 1.7),
    "car": (1.8, 4.4, 1.5),
    "box": (0.6, 0.6, 0.6),
}

WallName = Literal["left", "right", "far", "near"]


def _positive(name: str, value: float) -> None:
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive length in metres, got {value}")


def _floats(name: str, value: object, n: int) -> tuple[float, ...]:
    """*value* as a tuple of *n* finite floats, or ``ValueError`` naming *name*."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {n} numbers, got {value!r}") from None
    if a.shape != (n,):
        raise ValueError(f"{name} must be {n} numbers, got shape {a.shape}: {value!r}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    return tuple(float(v) for v in a)


def _base(base_m: float) -> None:
    if not (np.isfinite(base_m) and base_m >= 0):
        raise ValueError(f"base_m must be a height in metres on or above the ground (>= 0), got {base_m}")


def _colour(color_bgr: object) -> tuple[int, int, int] | None:
    """None, or three whole numbers in [0, 255] as ints."""
    if color_bgr is None:
        return None
    c = _floats("color_bgr", color_bgr, 3)
    if not all(0 <= v <= 255 and v == int(v) for v in c):
        raise ValueError(f"color_bgr must be three whole numbers from 0 to 255 (B, G, R), got {color_bgr!r}")
    return (int(c[0]), int(c[1]), int(c[2]))


@dataclass(frozen=True)
class Box:
    """An upright box standing on (or above) the ground.

    Parameters
    ----------
    center_m : (float, float)
        Footprint centre ``(x, y)`` in the world frame (m).
    size_m : (float, float, float)
        ``(width, depth, height)`` along the box's local x, y and z (m), > 0.
    yaw_deg : float
        Turn about the vertical (deg, + clockwise from above).
    base_m : float
        Height of the bottom face above the ground (m), >= 0.
    class_name : str
        Object class; its key colour comes from :data:`CLASS_KEYS_BGR`
        unless *color_bgr* is given.
    color_bgr : (int, int, int) or None
        Surface colour override, whole numbers in [0, 255].

    Raises
    ------
    ValueError
        Naming the field: not two centre or three size numbers, a size <= 0,
        a non-finite value, a base below the ground, a colour outside [0, 255].

    Examples
    --------
    >>> Box((0.0, 5.0), (1.42, 0.05, 0.86), class_name="fence").top_m
    0.86
    """

    center_m: tuple[float, float]
    size_m: tuple[float, float, float]
    yaw_deg: float = 0.0
    base_m: float = 0.0
    class_name: str = "box"
    color_bgr: tuple[int, int, int] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _floats("center_m", self.center_m, 2))
        size = _floats("size_m", self.size_m, 3)
        for i, name in enumerate(("width", "depth", "height")):
            _positive(f"size_m[{i}] ({name})", size[i])
        object.__setattr__(self, "size_m", size)
        if not np.isfinite(self.yaw_deg):
            raise ValueError(f"yaw_deg must be finite, got {self.yaw_deg}")
        _base(self.base_m)
        object.__setattr__(self, "color_bgr", _colour(self.color_bgr))

    @property
    def top_m(self) -> float:
        """Height of the top face (m)."""
        return self.base_m + self.size_m[2]

    @property
    def shape(self) -> str:
        """``"box"``."""
        return "box"

    def corners_m(self) -> np.ndarray:
        """The eight corners in the world frame, shape (8, 3), metres."""
        w, d, h = self.size_m
        local = np.array(
            [
                [sx * w / 2, sy * d / 2, self.base_m + sz * h]
                for sz in (0, 1)
                for sy in (-1, 1)
                for sx in (-1, 1)
            ]
        )
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        rot = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        return local @ rot.T + np.array([self.center_m[0], self.center_m[1], 0.0])


@dataclass(frozen=True)
class Cylinder:
    """An upright circular cylinder (pillar, bollard, tree trunk).

    Parameters
    ----------
    center_m : (float, float)
        Axis position ``(x, y)`` (m).
    radius_m, height_m : float
        Radius and height (m), > 0.
    base_m : float
        Height of the bottom disc above the ground (m), >= 0.
    class_name : str
        Object class (key colour from :data:`CLASS_KEYS_BGR`).
    color_bgr : (int, int, int) or None
        Surface colour override, whole numbers in [0, 255].

    Raises
    ------
    ValueError
        As :class:`Box`.
    """

    center_m: tuple[float, float]
    radius_m: float
    height_m: float
    base_m: float = 0.0
    class_name: str = "pillar"
    color_bgr: tuple[int, int, int] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _floats("center_m", self.center_m, 2))
        _positive("radius_m", self.radius_m)
        _positive("height_m", self.height_m)
        _base(self.base_m)
        object.__setattr__(self, "color_bgr", _colour(self.color_bgr))

    @property
    def top_m(self) -> float:
        """Height of the top disc (m)."""
        return self.base_m + self.height_m

    @property
    def shape(self) -> str:
        """``"cylinder"``."""
        return "cylinder"

    @property
    def size_m(self) -> tuple[float, float, float]:
        """``(diameter, diameter, height)`` (m)."""
        return (2 * self.radius_m, 2 * self.radius_m, self.height_m)

    @property
    def yaw_deg(self) -> float:
        """0 (a cylinder has no heading)."""
        return 0.0


SceneObject = Box | Cylinder


@dataclass(frozen=True)
class Street:
    """Objects on an infinite textured ground plane under a sky.

    Parameters
    ----------
    objects : tuple of Box or Cylinder
        The objects; instance id ``k + 1`` is ``objects[k]``.
    ground_texture : {"checker", "noise"}
        Checkerboard of *tile_m* squares (edges visible at every distance), or
        value noise of the same scale.
    tile_m : float
        Texture scale (m).
    """

    objects: tuple[SceneObject, ...] = ()
    ground_texture: Literal["checker", "noise"] = "checker"
    tile_m: float = 0.5

    def __post_init__(self) -> None:
        _positive("tile_m", self.tile_m)
        if self.ground_texture not in ("checker", "noise"):
            raise ValueError(f"ground_texture must be 'checker' or 'noise', got {self.ground_texture!r}")


@dataclass(frozen=True)
class Opening:
    """A door or window: a labelled rectangle painted on a corridor wall.

    Parameters
    ----------
    wall : {"left", "right", "far", "near"}
        ``left``/``right`` are the walls at ``x = -/+ width/2``; ``far``/``near``
        the end walls at ``y = +/- length/2``.
    offset_m : float
        Centre of the opening along the wall from the wall's middle (m): along
        +y on the side walls, along +x on the end walls.
    width_m, height_m : float
        Size (m).
    bottom_m : float
        Height of the lower edge above the floor (m): 0 for a door.
    """

    wall: WallName
    offset_m: float = 0.0
    width_m: float = 0.9
    height_m: float = 2.0
    bottom_m: float = 0.0

    def __post_init__(self) -> None:
        if self.wall not in ("left", "right", "far", "near"):
            raise ValueError(f"wall must be left, right, far or near, got {self.wall!r}")
        _positive("width_m", self.width_m)
        _positive("height_m", self.height_m)


@dataclass(frozen=True)
class Corridor:
    """A closed corridor (or room): floor, two side walls, two end walls, ceiling.

    The corridor runs along the world y axis, centred on the origin: floor
    ``x in [-width/2, width/2]``, ``y in [-length/2, length/2]`` at ``z = 0``
    (label ``ground``), ceiling at ``z = height_m``. Doors and windows are
    rectangles on the walls, labelled ``door``/``window`` and coplanar with
    the wall (the range image sees the wall plane there).

    Parameters
    ----------
    width_m, height_m, length_m : float
        Inner size (m), > 0.
    doors, windows : tuple of Opening
        Openings; an opening must lie within its wall.
    objects : tuple of Box or Cylinder
        Objects inside the corridor.

    Examples
    --------
    >>> c = Corridor(2.0, 3.0, 20.0, doors=(Opening("left", 2.0),))
    >>> c.bounds_m
    ((-1.0, 1.0), (-10.0, 10.0), (0.0, 3.0))
    """

    width_m: float
    height_m: float
    length_m: float
    doors: tuple[Opening, ...] = ()
    windows: tuple[Opening, ...] = field(default=())
    objects: tuple[SceneObject, ...] = ()

    def __post_init__(self) -> None:
        _positive("width_m", self.width_m)
        _positive("height_m", self.height_m)
        _positive("length_m", self.length_m)
        for kind, openings in (("door", self.doors), ("window", self.windows)):
            for op in openings:
                span = self.length_m if op.wall in ("left", "right") else self.width_m
                if (
                    abs(op.offset_m) + op.width_m / 2 > span / 2 + 1e-9
                    or op.bottom_m < 0
                    or (op.bottom_m + op.height_m > self.height_m + 1e-9)
                ):
                    raise ValueError(f"{kind} {op} does not fit on the {op.wall} wall")

    @property
    def bounds_m(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """``((x_min, x_max), (y_min, y_max), (z_min, z_max))`` of the inner space (m)."""
        w, length = self.width_m / 2, self.length_m / 2
        return ((-w, w), (-length, length), (0.0, self.height_m))


def nearest_horizontal_distance_m(obj: SceneObject, point_m: tuple[float, float]) -> tuple[float, np.ndarray]:
    """Horizontal distance from *point_m* to the nearest point of an object's footprint.

    Parameters
    ----------
    obj : Box or Cylinder
    point_m : (float, float)
        ``(x, y)`` in the world frame (m), e.g. the camera position.

    Returns
    -------
    distance_m : float
        0 if the point lies inside the footprint.
    nearest_m : numpy.ndarray, shape (2,)
        The nearest footprint point ``(x, y)``.

    Examples
    --------
    >>> d, p = nearest_horizontal_distance_m(Cylinder((3.0, 4.0), 1.0, 2.0), (0.0, 0.0))
    >>> round(d, 9), p.round(9).tolist()  # 5 - radius
    (4.0, [2.4, 3.2])
    """
    px, py = point_m
    cx, cy = obj.center_m
    if isinstance(obj, Cylinder):
        dist = math.hypot(px - cx, py - cy)
        if dist <= obj.radius_m:
            return 0.0, np.array([px, py], dtype=float)
        k = obj.radius_m / dist
        return dist - obj.radius_m, np.array([cx + (px - cx) * k, cy + (py - cy) * k])
    c, s = math.cos(math.radians(obj.yaw_deg)), math.sin(math.radians(obj.yaw_deg))
    dx, dy = px - cx, py - cy
    lx, ly = c * dx - s * dy, s * dx + c * dy  # world -> local (inverse of the yaw rotation)
    w, d = obj.size_m[0] / 2, obj.size_m[1] / 2
    qx, qy = min(max(lx, -w), w), min(max(ly, -d), d)
    nearest = np.array([cx + c * qx + s * qy, cy - s * qx + c * qy])
    return math.hypot(lx - qx, ly - qy), nearest
