# Type stubs of camproj (the C extension camproj._camproj, re-exported by the package).
# Arrays are numpy arrays; inputs may be any object with the buffer protocol.
import enum
import os
from typing import Any, Literal, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating[Any]]
ArrayLike = npt.ArrayLike
PathLike = Union[str, bytes, os.PathLike]
Size = Tuple[int, int]
Backend = Literal["auto", "cpu", "vulkan"]
DistortionModel = Literal["none", "brown_conrady", "kannala_brandt", "unified", "extended_unified",
                          "double_sphere", "fov", "mei", "fisheye624", "thin_prism_fisheye"]
ViewProjection = Literal["pinhole", "cylindrical", "equirectangular", "stereographic"]
Interpolation = Literal["bilinear", "nearest", "bicubic"]
Border = Literal["constant", "replicate", "transparent"]

__version__: str
library_version: str
DISTORTION_MODELS: Tuple[str, ...]
DEPTH_NO_POINT: int

class Status(enum.IntEnum):
    OK = 0
    BEHIND_CAMERA = 1
    NONFINITE = 2
    OUT_OF_DOMAIN = 3
    NOT_CONVERGED = 4
    OUTSIDE_IMAGE = 5
    OCCLUDED = 6
    NO_DEPTH = 7

Counts = dict[Status, int]

class Error(Exception):
    status: int
class InvalidArgumentError(Error, ValueError): ...
class SizeOverflowError(Error, ValueError): ...
class BufferOverlapError(Error, ValueError): ...
class SingularError(Error, ArithmeticError): ...
class AtInfinityError(Error, ArithmeticError): ...
class UnsupportedError(Error, NotImplementedError): ...
class OutOfMemoryError(Error, MemoryError): ...
class DeviceOutOfMemoryError(Error, MemoryError): ...
class DeviceError(Error, RuntimeError): ...
class DeviceLostError(Error, RuntimeError): ...
class NoDeviceError(Error, RuntimeError): ...
class FileError(Error, OSError): ...
class ParseError(Error, ValueError): ...

class Projection(NamedTuple):
    uv: Optional[FloatArray]
    depth: Optional[FloatArray]
    status: Optional[npt.NDArray[np.uint8]]
    @property
    def counts(self) -> Counts: ...

class PointsResult(NamedTuple):
    points: FloatArray
    status: Optional[npt.NDArray[np.uint8]]
    @property
    def counts(self) -> Counts: ...

class MapResult(NamedTuple):
    map: npt.NDArray[np.float32]
    status: Optional[npt.NDArray[np.uint8]]
    @property
    def counts(self) -> Counts: ...

class DepthResult(NamedTuple):
    depth: npt.NDArray[Any]
    index: Optional[npt.NDArray[np.uint32]]
    hits: Optional[npt.NDArray[np.uint32]]
    @property
    def counts(self) -> Counts: ...

class Jacobians(NamedTuple):
    uv: npt.NDArray[np.float64]
    point: npt.NDArray[np.float64]
    rotation: npt.NDArray[np.float64]
    translation: npt.NDArray[np.float64]
    intrinsics: Optional[npt.NDArray[np.float64]]
    lens: Optional[npt.NDArray[np.float64]]
    status: npt.NDArray[np.uint8]
    @property
    def counts(self) -> Counts: ...

class ColorsResult(NamedTuple):
    colors: np.ndarray
    status: npt.NDArray[np.uint8]
    @property
    def counts(self) -> Counts: ...

class VisibilityResult(NamedTuple):
    status: npt.NDArray[np.uint8]
    @property
    def counts(self) -> Counts: ...

class Context:
    def __init__(self, backend: Backend = "auto", *, threads: Optional[int] = None,
                 device: Union[int, str, None] = None, validation: bool = False) -> None: ...
    @property
    def info(self) -> dict[str, Any]: ...
    @property
    def backend(self) -> Literal["cpu", "vulkan"]: ...
    @property
    def closed(self) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Context": ...
    def __exit__(self, *exc: object) -> None: ...

class ResidentPoints:
    def __init__(self, points: ArrayLike, ctx: Optional[Context] = None) -> None: ...
    def __len__(self) -> int: ...
    def close(self) -> None: ...

class Camera:
    @classmethod
    def opencv(cls, K: ArrayLike, D: Optional[ArrayLike] = None, rvec: Optional[ArrayLike] = None,
               tvec: Optional[ArrayLike] = None, size: Optional[Size] = None) -> "Camera": ...
    @classmethod
    def fisheye(cls, K: ArrayLike, D: ArrayLike, rvec: Optional[ArrayLike] = None,
                tvec: Optional[ArrayLike] = None, size: Optional[Size] = None) -> "Camera": ...
    @classmethod
    def perspective(cls, K: ArrayLike, distortion: DistortionModel = "none",
                    coefficients: Optional[ArrayLike] = None, *, rvec: Optional[ArrayLike] = None,
                    tvec: Optional[ArrayLike] = None, R: Optional[ArrayLike] = None,
                    t: Optional[ArrayLike] = None, size: Optional[Size] = None,
                    image_plane: Literal["front", "inverted"] = "front") -> "Camera": ...
    @classmethod
    def from_physical(cls, f_mm: float, k_u: float, k_v: float, u0: float, v0: float,
                      theta: float = ..., *, rvec: Optional[ArrayLike] = None,
                      tvec: Optional[ArrayLike] = None, R: Optional[ArrayLike] = None,
                      t: Optional[ArrayLike] = None, size: Optional[Size] = None,
                      image_plane: Literal["front", "inverted"] = "front") -> "Camera": ...
    @classmethod
    def affine(cls, M: ArrayLike, size: Optional[Size] = None) -> "Camera": ...
    @classmethod
    def orthographic(cls, sx: float, sy: float, cx: float, cy: float, *,
                     rvec: Optional[ArrayLike] = None, tvec: Optional[ArrayLike] = None,
                     R: Optional[ArrayLike] = None, t: Optional[ArrayLike] = None,
                     size: Optional[Size] = None) -> "Camera": ...
    def weak_perspective(self, reference_depth: float) -> "Camera": ...
    def with_size(self, size: Optional[Size]) -> "Camera": ...
    def to_opencv(self) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]: ...
    def projection_matrix(self) -> npt.NDArray[np.float64]: ...
    def optimal_new_K(self, alpha: float, new_size: Optional[Size] = None
                      ) -> Tuple[npt.NDArray[np.float64], Tuple[int, int, int, int]]: ...
    def balanced_new_K(self, balance: float = 0.0, R: Optional[ArrayLike] = None,
                       new_size: Optional[Size] = None, fov_scale: float = 1.0) -> npt.NDArray[np.float64]: ...
    def project(self, points: Union[ArrayLike, ResidentPoints],
                out: Optional[Sequence[Optional[np.ndarray]]] = None,
                ctx: Optional[Context] = None) -> Projection: ...
    def unproject(self, pixels: ArrayLike, depth: ArrayLike,
                  out: Optional[Sequence[Optional[np.ndarray]]] = None, ctx: Optional[Context] = None,
                  *, max_iterations: Optional[int] = None, tolerance: Optional[float] = None) -> PointsResult: ...
    def undistort_points(self, pixels: ArrayLike, R: Optional[ArrayLike] = None,
                         P: Optional[ArrayLike] = None,
                         out: Optional[Sequence[Optional[np.ndarray]]] = None,
                         ctx: Optional[Context] = None, *, max_iterations: Optional[int] = None,
                         tolerance: Optional[float] = None) -> PointsResult: ...
    def jacobians(self, points: ArrayLike, ctx: Optional[Context] = None, *,
                  opencv: bool = False, rvec: Optional[ArrayLike] = None) -> Any: ...
    def undistort_map(self, size: Optional[Size] = None, R: Optional[ArrayLike] = None,
                      new_K: Optional[ArrayLike] = None, projection: ViewProjection = "pinhole",
                      out: Optional[Tuple[np.ndarray, Optional[np.ndarray]]] = None,
                      ctx: Optional[Context] = None) -> MapResult: ...
    def render_depth(self, points: Union[ArrayLike, ResidentPoints], size: Optional[Size] = None, *,
                     dtype: Any = "float32", measure: Literal["z", "range"] = "z",
                     min_depth: float = 0.0, max_depth: float = 0.0, splat_radius: int = 0,
                     units_per_metre: float = 1000.0, empty_value: float = 0.0,
                     index: bool = False, hits: bool = False,
                     out: Optional[Sequence[Optional[np.ndarray]]] = None,
                     ctx: Optional[Context] = None) -> DepthResult: ...
    def sample_colors(self, points: ArrayLike, image: np.ndarray, *, interpolation: Interpolation = "bilinear",
                      border: Border = "constant", border_value: float = 0.0, occlusion_aware: bool = False,
                      depth: Optional[np.ndarray] = None, tolerance: Optional[float] = None,
                      relative_tolerance: Optional[float] = None, splat_radius: int = 0,
                      measure: Literal["z", "range"] = "z",
                      out: Optional[Tuple[Optional[np.ndarray], Optional[np.ndarray]]] = None,
                      ctx: Optional[Context] = None) -> ColorsResult: ...
    def visibility(self, points: ArrayLike, depth: Optional[np.ndarray] = None, *, tolerance: Optional[float] = None,
                   relative_tolerance: Optional[float] = None, splat_radius: int = 0,
                   measure: Literal["z", "range"] = "z", out: Optional[np.ndarray] = None,
                   ctx: Optional[Context] = None) -> VisibilityResult: ...
    model: str
    image_plane: str
    K: npt.NDArray[np.float64]
    fx: float
    fy: float
    cx: float
    cy: float
    skew: float
    distortion: str
    D: npt.NDArray[np.float64]
    R: npt.NDArray[np.float64]
    t: npt.NDArray[np.float64]
    tvec: npt.NDArray[np.float64]
    rvec: npt.NDArray[np.float64]
    centre: npt.NDArray[np.float64]
    size: Optional[Size]
    reference_depth: Optional[float]
    affine_matrix: Optional[npt.NDArray[np.float64]]

class Undistorter:
    def __init__(self, camera: Camera, dtype: Any, channels: int = 1, *, size: Optional[Size] = None,
                 R: Optional[ArrayLike] = None, new_K: Optional[ArrayLike] = None,
                 projection: ViewProjection = "pinhole", interpolation: Interpolation = "bilinear",
                 border: Border = "constant", border_value: Union[float, Sequence[float]] = 0,
                 mode: Literal["map", "fused"] = "map", ctx: Optional[Context] = None) -> None: ...
    def __call__(self, frame: np.ndarray, out: Optional[np.ndarray] = None) -> np.ndarray: ...
    @property
    def size(self) -> Size: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Undistorter": ...
    def __exit__(self, *exc: object) -> None: ...

def default_context() -> Context: ...
def remap(src: np.ndarray, map: Union[np.ndarray, Tuple[np.ndarray, np.ndarray]],
          out: Optional[np.ndarray] = None, interpolation: Interpolation = "bilinear",
          border: Border = "constant", border_value: Union[float, Sequence[float]] = 0,
          ctx: Optional[Context] = None) -> np.ndarray: ...
def read_calibration(path: PathLike, format: str = "auto") -> dict[str, Any]: ...
def write_calibration(path: PathLike, camera: Camera, format: str = "auto") -> None: ...
def status_name(code: int) -> str: ...
def list_devices() -> list[dict[str, Any]]: ...
