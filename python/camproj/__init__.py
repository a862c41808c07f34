"""camproj: camera models, lens distortion and undistortion on numpy arrays.

The C library camproj (a CPU reference path in double precision and Vulkan compute shaders)
reached through the buffer protocol: numpy arrays of float32 or float64 in any strides are
read in place, results are written into ``out=`` arrays when given, and the GIL is released
during every bulk call, so threads sharing one ``Context`` run in parallel.

Quick start::

    import numpy as np, camproj
    cam = camproj.Camera.opencv(K, D, rvec, tvec, size=(1920, 1080))
    uv, depth, status = cam.project(points)          # points: (n, 3) world frame
    ok = status == camproj.Status.OK
    map_, st = cam.undistort_map()                     # cv2.remap(img, map_, None, ...)
    und = camproj.Undistorter(cam, np.uint8, 3)        # per frame: und(frame)

Conventions are OpenCV's: K in pixels with pixel centres at integer coordinates,
distortion coefficients in OpenCV's order, rvec/tvec taking world points to the camera
frame. Errors raise ``camproj.Error`` subclasses carrying the library's message (bad
arguments are also ``ValueError``, missing files ``OSError``...).
"""

from ._camproj import (  # noqa: F401  (the public API)
    BACKENDS,
    BORDERS,
    CALIBRATION_FORMATS,
    CAMERA_MODELS,
    DEPTH_MEASURES,
    DEPTH_NO_POINT,
    DEVICE_TYPES,
    DISTORTION_MODELS,
    INTERPOLATIONS,
    RIG_FORMATS,
    UNDISTORTER_MODES,
    VIEW_PROJECTIONS,
    AtInfinityError,
    BufferOverlapError,
    Camera,
    ColorsResult,
    Context,
    DepthResult,
    DeviceError,
    DeviceLostError,
    DeviceOutOfMemoryError,
    Error,
    FileError,
    InvalidArgumentError,
    Jacobians,
    MapResult,
    NoDeviceError,
    OutOfMemoryError,
    ParseError,
    PointsResult,
    Projection,
    ResidentPoints,
    SingularError,
    SizeOverflowError,
    Status,
    Undistorter,
    UnsupportedError,
    VisibilityResult,
    default_context,
    library_version,
    list_devices,
    read_calibration,
    remap,
    status_name,
    write_calibration,
)

__version__ = library_version

__all__ = [
    "Camera", "Context", "ResidentPoints", "Undistorter", "Status",
    "Projection", "PointsResult", "MapResult", "DepthResult", "Jacobians",
    "ColorsResult", "VisibilityResult",
    "Error", "InvalidArgumentError", "SizeOverflowError", "BufferOverlapError",
    "SingularError", "AtInfinityError", "UnsupportedError", "OutOfMemoryError",
    "DeviceOutOfMemoryError", "DeviceError", "DeviceLostError", "NoDeviceError",
    "FileError", "ParseError",
    "default_context", "read_calibration", "write_calibration", "remap",
    "status_name", "list_devices", "DISTORTION_MODELS", "DEPTH_NO_POINT",
    "BACKENDS", "DEVICE_TYPES", "INTERPOLATIONS", "BORDERS", "VIEW_PROJECTIONS",
    "DEPTH_MEASURES", "UNDISTORTER_MODES", "CAMERA_MODELS", "CALIBRATION_FORMATS",
    "RIG_FORMATS",
    "library_version",
]
