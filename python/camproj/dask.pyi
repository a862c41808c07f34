# Typing of camproj.dask (dask.py): Dask arrays are Any here, as dask.array gives no types
# mypy --strict can follow.
from typing import Any, Callable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import Camera

def project(points: Any, camera: Camera, *, backend: str = "cpu") -> Tuple[Any, Any, Any]: ...
def render_depth(points: Any, camera: Camera, size: Optional[Tuple[int, int]] = None, *,
                 measure: str = "z", min_depth: float = 0.0, max_depth: float = 0.0,
                 splat_radius: int = 0, empty_value: float = 0.0, index: bool = False,
                 backend: str = "cpu", split_every: int = 8) -> Any: ...
def colorize(points: Any, cameras: Sequence[Camera], images: Sequence[Any], *,
             normals: Any = None, view_indices: Optional[Sequence[int]] = None,
             read_image: Optional[Callable[[str], npt.NDArray[Any]]] = None,
             dtype: Any = None, channels: Optional[int] = None, backend: str = "cpu",
             split_every: int = 8, **options: Any) -> Tuple[Any, Any, Any, Any]: ...
