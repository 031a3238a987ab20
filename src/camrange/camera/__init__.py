"""Camera models, pose, camera files and FOV conversions.

Frames (everywhere in camrange): camera x right, y down, z forward; ground x
right, y forward, z up with the camera at height ``pose.height_m``.
"""

from camrange.camera.base import (
    CAMERA_MODELS,
    Camera,
    CameraModel,
    ModelName,
    field_of_view_deg,
    model_name,
)
from camrange.camera.conversions import (
    focal_px_from_fov,
    fov_deg_from_focal_px,
    fov_from_sensor_deg,
    pinhole_from_fov,
)
from camrange.camera.equirect import Equirectangular
from camrange.camera.fisheye import (
    FISHEYE_PROJECTIONS,
    Fisheye,
    FisheyeProjection,
    angle_of_radius,
    radius_of_angle,
)
from camrange.camera.fov_linear import FovLinear
from camrange.camera.io import (
    camera_from_dict,
    camera_to_dict,
    load_camera,
    load_camera_model,
    read_camera_file,
    read_camera_file_and_format,
    read_kitti_calib,
    read_opencv_yaml,
    save_camera,
)
from camrange.camera.pinhole import Pinhole
from camrange.camera.pose import Pose, PoseUncertainty, rotation_ground_from_camera

__all__ = [
    "CAMERA_MODELS",
    "FISHEYE_PROJECTIONS",
    "Camera",
    "CameraModel",
    "Equirectangular",
    "Fisheye",
    "FisheyeProjection",
    "FovLinear",
    "ModelName",
    "Pinhole",
    "Pose",
    "PoseUncertainty",
    "angle_of_radius",
    "camera_from_dict",
    "camera_to_dict",
    "field_of_view_deg",
    "focal_px_from_fov",
    "fov_deg_from_focal_px",
    "fov_from_sensor_deg",
    "load_camera",
    "load_camera_model",
    "model_name",
    "pinhole_from_fov",
    "radius_of_angle",
    "read_camera_file",
    "read_camera_file_and_format",
    "read_kitti_calib",
    "read_opencv_yaml",
    "rotation_ground_from_camera",
    "save_camera",
]
