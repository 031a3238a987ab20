"""360-degree and fisheye images: projections, sky view factor, region measures, room layout.

Each module has one job; their public names are re-exported here, one block per module.
"""

from camrange.omni._files import MASK_KINDS, read_mask
from camrange.omni.boundaries import WALL_LIKE, boundaries_from_mask, find_boundaries
from camrange.omni.classify import (
    CHANNELS,
    SkyClassification,
    channel_values,
    circle_mask,
    classify_sky,
    find_circle,
    gamma_back_correct,
    otsu_threshold,
)
from camrange.omni.cube import (
    CUBE_DICE_CELLS,
    CUBE_FACE_ANGLES_DEG,
    CUBE_FACES,
    CUBE_LAYOUTS,
    CubeMap,
    cube_face_camera,
    cube_to_equirect,
    equirect_to_cube,
    join_cube,
    split_cube,
)
from camrange.omni.layout import (
    Boundaries,
    RoomLayout,
    Wall,
    estimate_layout,
    floor_points_m,
    predicted_boundaries,
)
from camrange.omni.layout_io import AnnotatedLayout, read_boundaries, read_boundary_csv, read_layout_json
from camrange.omni.lens import NAMED_LENSES, ImageCircle, Lens, parse_lens
from camrange.omni.project import (
    INTERPOLATIONS,
    SamplingMaps,
    clear_maps_cache,
    from_equirect,
    maps_cache_info,
    remap,
    remap_maps,
    sampling_maps,
    to_equirect,
    valid_mask,
    view_rotation,
)
from camrange.omni.regions import RegionTable, measure_regions
from camrange.omni.svf import (
    SVF_METHODS,
    HemisphereGeometry,
    SvfResult,
    hemisphere_geometry,
    sky_view_factor,
    steyn_svf,
)

__all__ = [
    # project, cube
    "CUBE_DICE_CELLS",
    "CUBE_FACES",
    "CUBE_FACE_ANGLES_DEG",
    "CUBE_LAYOUTS",
    "INTERPOLATIONS",
    "CubeMap",
    "SamplingMaps",
    "clear_maps_cache",
    "cube_face_camera",
    "cube_to_equirect",
    "equirect_to_cube",
    "from_equirect",
    "join_cube",
    "maps_cache_info",
    "remap",
    "remap_maps",
    "sampling_maps",
    "split_cube",
    "to_equirect",
    "valid_mask",
    "view_rotation",
]

# classify, lens, svf
__all__ += [
    "CHANNELS",
    "NAMED_LENSES",
    "SVF_METHODS",
    "HemisphereGeometry",
    "ImageCircle",
    "Lens",
    "SkyClassification",
    "SvfResult",
    "channel_values",
    "circle_mask",
    "classify_sky",
    "find_circle",
    "gamma_back_correct",
    "hemisphere_geometry",
    "otsu_threshold",
    "parse_lens",
    "sky_view_factor",
    "steyn_svf",
]

# regions, layout, boundaries, layout_io, masks (the paper's formulas stay in camrange.omni.paper_vsvf)
__all__ += [
    "MASK_KINDS",
    "WALL_LIKE",
    "AnnotatedLayout",
    "Boundaries",
    "RegionTable",
    "RoomLayout",
    "Wall",
    "boundaries_from_mask",
    "estimate_layout",
    "find_boundaries",
    "floor_points_m",
    "measure_regions",
    "predicted_boundaries",
    "read_boundaries",
    "read_boundary_csv",
    "read_layout_json",
    "read_mask",
]
