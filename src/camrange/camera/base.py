"""The camera-model protocol, the mounted camera (model + pose), and ground geometry."""

from __future__ import annotations

import functools
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from typing import Literal, Protocol, cast, runtime_checkable

import numpy as np

from camrange.camera._ahead import ahead_in_view, ground_distance_m
from camrange.camera.equirect import Equirectangular
from camrange.camera.fisheye import Fisheye
from camrange.camera.fov_linear import FovLinear
from camrange.camera.pinhole import Pinhole
from camrange.camera.pose import Pose, PoseUncertainty

__all__ = [
    "CAMERA_MODELS",
    "HORIZON_REACH_HEIGHTS",
    "Camera",
    "CameraModel",
    "ModelName",
    "field_of_view_deg",
    "model_name",
]

ModelName = Literal["pinhole", "fov_linear", "fisheye", "equirectangular"]

#: Camera-model classes by the name used in camera files and on the command line.
CAMERA_MODELS: dict[str, type] = {
    "pinhole": Pinhole,
    "fov_linear": FovLinear,
    "fisheye": Fisheye,
    "equirectangular": Equirectangular,
}


_MODEL_CLASSES = tuple(CAMERA_MODELS.values())


def _shown(value: object) -> str:
    """``type repr`` of a wrong argument, the repr cut to 40 characters."""
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


#: How far beyond the image (in image heights) :meth:`Camera.horizon_row` still gives a row.
HORIZON_REACH_HEIGHTS = 10.0


@runtime_checkable
class CameraModel(Protocol):
    """What every camera model provides (frames: x right, y down, z forward)."""

    @property
    def width(self) -> int:
        """Image width (px)."""
        ...

    @property
    def height(self) -> int:
        """Image height (px)."""
        ...

    @property
    def fx(self) -> float:
        """Horizontal focal length near the axis (px per unit tangent / radian)."""
        ...

    @property
    def fy(self) -> float:
        """Vertical focal length near the axis (px)."""
        ...

    def project(self, points: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) -> pixels (..., 2)."""
        ...

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Pixels (..., 2) -> unit rays (..., 3)."""
        ...

    def scaled(self, width: int, height: int) -> CameraModel:
        """The same camera for a resized image."""
        ...


def model_name(model: CameraModel) -> str:
    """The camera-file name of a model instance (``"pinhole"``, ...)."""
    for name, cls in CAMERA_MODELS.items():
        if isinstance(model, cls):
            return name
    raise TypeError(f"unknown camera model {type(model).__name__}")


def _principal(model: CameraModel) -> tuple[float, float]:
    cx = getattr(model, "cx", (model.width - 1) / 2.0)
    cy = getattr(model, "cy", (model.height - 1) / 2.0)
    return float(cx), float(cy)


def field_of_view_deg(model: CameraModel) -> tuple[float, float]:
    """Horizontal and vertical field of view (deg) through the principal point.

    Measured between the rays of the left/right (top/bottom) image edges on the
    principal row (column): ``-0.5`` and ``size - 0.5`` for OpenCV-convention
    models, the first and last pixel centres for :class:`FovLinear` (the paper's
    convention). Equirectangular images give (360, 180). The edges' off-axis
    angles are signed (+ right, down): their difference is the angle the image
    spans, also for a principal point outside the image (a crop), where both
    edges lie on one side of the axis; a fisheye's may exceed 180.

    Examples
    --------
    >>> crop = Pinhole(500.0, 500.0, -300.0, 239.5, 640, 480)  # the axis 299.5 px left of the image
    >>> # atan(939.5 / 500) - atan(299.5 / 500), 2 atan(240 / 500)
    >>> [round(fov, 4) for fov in field_of_view_deg(crop)]
    [31.0566, 51.282]
    """
    if isinstance(model, Equirectangular):
        return 360.0, 180.0
    if isinstance(model, FovLinear):
        return model.horizontal_fov_deg, model.vertical_fov_deg
    cx, cy = _principal(model)
    edges = np.array([[-0.5, cy], [model.width - 0.5, cy], [cx, -0.5], [cx, model.height - 0.5]])
    rays = model.unproject(edges)
    off_axis = np.degrees(np.arccos(np.clip(rays[:, 2], -1.0, 1.0)))
    if isinstance(model, Fisheye):
        off_axis = np.where(np.isnan(off_axis), model.fov_deg / 2.0, off_axis)
    # which side of the axis each edge lies on: - left (top), + right (bottom)
    side = np.sign(np.array([-0.5 - cx, model.width - 0.5 - cx, -0.5 - cy, model.height - 0.5 - cy]))
    signed = side * off_axis
    return float(signed[1] - signed[0]), float(signed[3] - signed[2])


@dataclass(frozen=True)
class Camera:
    """A camera model mounted at a pose, as a camera file describes it.

    Parameters
    ----------
    model : CameraModel
        Intrinsics (:class:`Pinhole`, :class:`FovLinear`, :class:`Fisheye`,
        :class:`Equirectangular`).
    pose : Pose
        Height above the ground and orientation.
    uncertainty : PoseUncertainty
        One-sigma errors for the distance engine's error propagation.
    class_heights_m : mapping of str to (float, float)
        User class-height priors ``name -> (mean_m, sd_m)`` that extend or
        override the built-in table of the size-based model.

    Raises
    ------
    TypeError
        A *model* that is no camera model (a name such as ``"pinhole"``), a
        *pose* that is no :class:`Pose` (a height, a dict), likewise
        *uncertainty* and *class_heights_m*, naming the field.
    """

    model: CameraModel
    pose: Pose
    uncertainty: PoseUncertainty = field(default_factory=PoseUncertainty)
    class_heights_m: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # a name or a number here failed later, far away, with AttributeError
        if not isinstance(self.model, _MODEL_CLASSES) and not isinstance(self.model, CameraModel):
            names = ", ".join(cls.__name__ for cls in _MODEL_CLASSES)
            raise TypeError(f"model must be a camera model ({names}), got {_shown(self.model)}")
        for name, cls in (("pose", Pose), ("uncertainty", PoseUncertainty)):
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f"{name} must be a {cls.__name__}, got {_shown(getattr(self, name))}")
        if not isinstance(self.class_heights_m, Mapping):
            shown = _shown(self.class_heights_m)
            raise TypeError(f"class_heights_m must be a mapping of name -> (mean_m, sd_m), got {shown}")

    @property
    def width(self) -> int:
        """Image width (px)."""
        return self.model.width

    @property
    def height(self) -> int:
        """Image height (px)."""
        return self.model.height

    def with_pose(self, pose: Pose) -> Camera:
        """A copy at another pose."""
        return Camera(self.model, pose, self.uncertainty, self.class_heights_m)

    def scaled(self, width: int, height: int) -> Camera:
        """A copy for frames resized to ``width x height``."""
        return Camera(self.model.scaled(width, height), self.pose, self.uncertainty, self.class_heights_m)

    def rays_ground(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays through pixels in the ground frame (x right, y forward, z up), (..., 3)."""
        return self.model.unproject(pixels) @ self.pose.rotation.T

    def ground_point(self, pixels: np.ndarray) -> np.ndarray:
        """Where pixels' rays meet the ground (exact model).

        Parameters
        ----------
        pixels : array_like, shape (..., 2)

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            ``(lateral_m, forward_m)`` on the ground; NaN for rays at or above
            the horizon (no intersection in front of the camera).

        Examples
        --------
        >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5))
        >>> cam.ground_point(np.array([319.5, 239.5 + 50.0])).round(6).tolist()  # 1.5 * 500 / 50
        [0.0, 15.0]
        """
        d = self.rays_ground(pixels)
        down = -d[..., 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(down > 1e-12, self.pose.height_m / down, np.nan)
        return np.stack([t * d[..., 0], t * d[..., 1]], axis=-1)

    def horizon_row(self) -> float:
        """Image row of the horizon straight ahead (px), or NaN when there is none in view.

        The row of the vanishing point of the camera's heading on the ground
        (``yaw_deg``): on the principal column for a camera that is not rolled,
        where rows below it (larger ``v``) see the ground; a rolled camera's
        horizon is a line turned with the image through this point. The row may
        lie outside ``[0, height)`` (a steeply pitched camera). It is NaN when
        the model cannot project the heading (it lies behind the camera or
        beyond a fisheye's FOV) or when the row is more than
        :data:`HORIZON_REACH_HEIGHTS` image heights beyond the image: a pinhole
        pitched by ``p`` has it ``fy tan(p)`` from the centre, which grows
        without bound (1e19 px at 90 deg) and says nothing about the image.

        Examples
        --------
        >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=45.0))
        >>> round(cam.horizon_row(), 6)  # cy - fy tan(45 deg)
        -260.5
        >>> cam.with_pose(Pose(1.5, pitch_deg=90.0)).horizon_row()  # looking straight down
        nan
        """
        yaw = self.pose.yaw
        heading = np.array([np.sin(yaw), np.cos(yaw), 0.0])
        row = float(self.model.project(self.pose.rotation.T @ heading)[1])
        reach = HORIZON_REACH_HEIGHTS * self.model.height
        if not -0.5 - reach <= row <= self.model.height - 0.5 + reach:  # also NaN
            return float("nan")
        return row

    def blind_area_m(self) -> float:
        """Ground distance (m) to the nearest visible ground straight ahead.

        Along the camera's heading, as the effective range is measured: for a
        camera that is not rolled, the ground seen by the centre of the last
        pixel row at the principal column (the paper's ``b``, tan(beta) = b / h);
        a rolled camera sees that line turned with the image, and its nearest
        point in view is where the line leaves the image
        (:func:`~camrange.camera._ahead.ahead_in_view`). 0 when the point
        straight below the camera is in view (a steeply pitched or fisheye
        camera); NaN if no ground straight ahead is in view.

        Examples
        --------
        >>> cam = Camera(Pinhole(500.0, 500.0, 319.5, 239.5, 640, 480), Pose(1.5, pitch_deg=10.0))
        >>> round(cam.blind_area_m(), 3), round(cam.with_pose(Pose(1.5, 10.0, 20.0)).blind_area_m(), 3)
        (2.096, 1.99)
        """
        nadir = self.model.project(self.pose.rotation.T @ np.array([0.0, 0.0, -1.0]))
        if np.all(np.isfinite(nadir)) and (
            -0.5 <= nadir[0] <= self.model.width - 0.5 and -0.5 <= nadir[1] <= self.model.height - 0.5
        ):
            return 0.0  # the camera sees the ground straight below it
        if self.pose.roll_deg != 0.0:  # the line ahead is turned in the image
            try:
                return _rolled_blind_area_m(cast(Hashable, self.model), self.pose)  # per fitted pose: cached
            except TypeError:  # an unhashable user-defined model
                return _rolled_blind_area_m.__wrapped__(self.model, self.pose)
        cx, _ = _principal(self.model)
        lateral, forward = self.ground_point(np.array([cx, self.model.height - 1.0]))
        if not forward > 0:  # the last row sees ground behind the camera, or none
            return float("nan")
        return float(np.hypot(lateral, forward))

    def field_of_view_deg(self) -> tuple[float, float]:
        """Horizontal and vertical field of view (deg); see :func:`field_of_view_deg`."""
        return field_of_view_deg(self.model)


@functools.lru_cache(maxsize=64)
def _rolled_blind_area_m(model: Hashable, pose: Pose) -> float:
    """:meth:`Camera.blind_area_m` of a rolled camera: the nearest ground straight ahead in view."""
    camera = Camera(cast(CameraModel, model), pose)
    view = ahead_in_view(camera, far=False)
    return float("nan") if view is None else float(ground_distance_m(camera, view[1]))
