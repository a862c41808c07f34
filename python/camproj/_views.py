"""Colour from many posed photographs in one call, over ColorAccumulator."""
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Optional, Sequence

import numpy as np

from ._camproj import ColorAccumulator, ColorViewsResult


def colorize_views(points: Any, cameras: Sequence[Any], images: Sequence[Any], *,
                   depths: Optional[Sequence[Any]] = None,
                   view_indices: Optional[Sequence[int]] = None, threads: int = 1,
                   **options: Any) -> ColorViewsResult:
    """The colour of each point of ``points`` (n, 3) from the photographs ``images`` taken by
    ``cameras`` (each with an image size, the photograph's): the ColorAccumulator of the
    points with the first image's dtype and channels and ``options`` (its keyword
    arguments: choice, normals, occlusion, tolerance, ...), every view added, its result.
    ``depths``: None, or one depth image (or None) per view to test occlusion against.
    ``view_indices``: the index each view is reported by (default 0, 1, ...). ``threads``
    views are added at once (the GIL is released while each is added); the result is the
    same bytes whatever their number."""
    if len(cameras) != len(images):
        raise ValueError(f"{len(cameras)} cameras for {len(images)} images")
    if depths is not None and len(depths) != len(images):
        raise ValueError(f"{len(depths)} depth images for {len(images)} images")
    indices = list(range(len(images))) if view_indices is None else [int(i) for i in view_indices]
    if len(indices) != len(images):
        raise ValueError(f"{len(indices)} view indices for {len(images)} images")
    if threads < 1:
        raise ValueError(f"threads must be at least 1, not {threads}")
    if not images:
        raise ValueError("no views: give at least one camera and image")
    first = np.asarray(images[0])
    channels = 1 if first.ndim == 2 else first.shape[2]
    with ColorAccumulator(points, first.dtype, channels, **options) as accumulator:
        def add(k: int) -> None:
            depth = None if depths is None else depths[k]
            accumulator.add_view(indices[k], cameras[k], images[k], depth)

        if threads == 1:
            for k in range(len(images)):
                add(k)
        else:
            with ThreadPoolExecutor(max_workers=threads) as pool:
                for done in [pool.submit(add, k) for k in range(len(images))]:
                    done.result()
        return accumulator.result()
