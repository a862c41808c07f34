"""camproj over Dask arrays: projection, depth images and multi-view colouring of clouds
larger than one machine, on Dask's schedulers (threads, processes, a ``distributed``
cluster), with results identical, byte for byte, to the single-machine API for any
chunking and any number of workers.

    import dask.array as da, camproj, camproj.dask
    points = da.from_array(cloud, chunks=(1_000_000, 3))    # or da.from_zarr, ...
    uv, depth, status = camproj.dask.project(points, camera)
    image = camproj.dask.render_depth(points, camera, measure="range").compute()
    result = camproj.dask.colorize(points, cameras, ["img0.jpg", ...], choice="nearest")

The points are an (n, 3) array chunked along its rows. Each worker process makes its own
camproj.Context of ``backend`` ("cpu" by default; "auto" or "vulkan" to use the worker's
GPU); cameras travel pickled (within one installation).

Depth images are made as partial images per chunk (depth and the global index of the
point that won each pixel), reduced by a minimum over (depth, index): associative and
commutative, so any reduction tree gives the image one process gives; a chunk sends only
the window of pixels its points wrote (nothing when none reaches the image). Colouring runs in two passes: each
view's depth image reduced over the chunks (computed, and kept on the workers, when
colorize is called), then each chunk coloured by a ColorAccumulator against the depth
images of only the views its points reach; photographs given as paths are read on the
workers, once per view. The optional module needs python3-dask (and python3-distributed
for clusters)."""
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import dask
import dask.array as da

from ._camproj import DEPTH_NO_POINT, ColorAccumulator, Context

__all__ = ["project", "render_depth", "colorize"]

_CONTEXTS: Dict[str, Context] = {}


def _context(backend: str) -> Context:
    """This process's context of `backend` (one per worker process, kept)."""
    if backend not in _CONTEXTS:
        _CONTEXTS[backend] = Context(backend)
    return _CONTEXTS[backend]


def _as_points(points: Any) -> da.Array:
    pts = da.asarray(points)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must be an (n, 3) dask array, not of shape {pts.shape}")
    if pts.dtype not in (np.float32, np.float64):
        pts = pts.astype(np.float64)
    if len(pts.chunks[1]) != 1:
        pts = pts.rechunk({1: 3})
    return pts


def _blocks(pts: da.Array) -> List[Tuple[Any, int]]:
    """Each chunk as a delayed block with the index of its first point."""
    offsets = np.concatenate([[0], np.cumsum(pts.chunks[0])[:-1]]).astype(np.int64)
    blocks = pts.to_delayed().ravel()
    return list(zip(blocks, (int(o) for o in offsets)))


def project(points: Any, camera: Any, *, backend: str = "cpu") -> Tuple[da.Array, da.Array, da.Array]:
    """Camera.project over every chunk: (uv (n, 2), depth (n,), status (n,) uint8) dask
    arrays, float64 for float64 points (float32 for float32), as Camera.project gives."""
    pts = _as_points(points)
    dtype = pts.dtype

    def block(b: np.ndarray) -> np.ndarray:
        r = camera.project(np.ascontiguousarray(b), ctx=_context(backend))
        out = np.empty((len(b), 4), np.float64)
        out[:, :2], out[:, 2], out[:, 3] = r.uv, r.depth, r.status
        return out

    packed = pts.map_blocks(block, dtype=np.float64, chunks=(pts.chunks[0], (4,)))
    return (packed[:, :2].astype(dtype), packed[:, 2].astype(dtype),
            packed[:, 3].astype(np.uint8))


class _Image:
    """A partial depth image, cropped to the pixels its points wrote: depth (float32, NaN
    where empty) and the global index of the point that won each pixel, for the window of
    the full image whose top-left pixel is (x0, y0). (An object, not a tuple: tuples in a
    Dask graph are tasks.)"""

    __slots__ = ("x0", "y0", "depth", "index")

    def __init__(self, x0: int, y0: int, depth: np.ndarray, index: np.ndarray) -> None:
        self.x0, self.y0, self.depth, self.index = x0, y0, depth, index


Partial = Optional[_Image]


def _partial_depth(block: np.ndarray, offset: int, camera: Any, size: Tuple[int, int],
                   options: Dict[str, Any], backend: str) -> Partial:
    """One chunk's depth image (float32) and its points' global indices over the pixels
    they wrote, or None when no point of the chunk wrote one (nothing to send, and no point
    of it in the image). A chunk that a view sees a corner of sends that corner."""
    r = camera.render_depth(np.ascontiguousarray(block), size, dtype="float32", index=True,
                            empty_value=float("nan"), ctx=_context(backend), **options)
    index = r.index.astype(np.uint32)
    hit = index != DEPTH_NO_POINT
    rows, cols = np.flatnonzero(hit.any(axis=1)), np.flatnonzero(hit.any(axis=0))
    if len(rows) == 0:
        return None
    y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    index = index[y0:y1, x0:x1].copy()
    index[index != DEPTH_NO_POINT] += np.uint32(offset)
    return _Image(x0, y0, r.depth[y0:y1, x0:x1].copy(), index)


def _nearer(*parts: Partial) -> Partial:
    """The per-pixel minimum over (depth, index) of partial images: the nearest point, the
    lowest index among equal float32 depths, as one render of all their points, over the
    union of their windows."""
    given = [p for p in parts if p is not None]
    if not given:
        return None
    x0, y0 = min(p.x0 for p in given), min(p.y0 for p in given)
    x1 = max(p.x0 + p.depth.shape[1] for p in given)
    y1 = max(p.y0 + p.depth.shape[0] for p in given)
    depth = np.full((y1 - y0, x1 - x0), np.nan, np.float32)
    index = np.full((y1 - y0, x1 - x0), DEPTH_NO_POINT, np.uint32)
    for p in given:
        h, w = p.depth.shape
        window = (slice(p.y0 - y0, p.y0 - y0 + h), slice(p.x0 - x0, p.x0 - x0 + w))
        held_d, held_i = depth[window], index[window]  # views: written in place
        d, i = p.depth, p.index
        take = (i != DEPTH_NO_POINT) & ((held_i == DEPTH_NO_POINT) | (d < held_d) |
                                        ((d == held_d) & (i < held_i)))
        held_d[take], held_i[take] = d[take], i[take]
    return _Image(x0, y0, depth, index)


def _full(part: Partial, size: Tuple[int, int]) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """A partial image spread over the full (h, w) image: depth (NaN where empty) and index
    (DEPTH_NO_POINT there); None for None."""
    if part is None:
        return None
    w, h = size
    depth = np.full((h, w), np.nan, np.float32)
    index = np.full((h, w), DEPTH_NO_POINT, np.uint32)
    window = (slice(part.y0, part.y0 + part.depth.shape[0]),
              slice(part.x0, part.x0 + part.depth.shape[1]))
    depth[window], index[window] = part.depth, part.index
    return depth, index


def _bounds(block: np.ndarray) -> Optional[List[List[float]]]:
    """A chunk's bounding box over its finite points ([lo, hi]), None when it has none."""
    finite = block[np.isfinite(block).all(axis=1)]
    if len(finite) == 0:
        return None
    return [finite.min(axis=0).astype(float).tolist(), finite.max(axis=0).astype(float).tolist()]


def _tree(parts: List[Any], split_every: int) -> Any:
    """The delayed reduction of partial images as a tree of split_every-way minimums."""
    while len(parts) > 1:
        parts = [dask.delayed(_nearer, pure=True)(*parts[k:k + split_every])
                 for k in range(0, len(parts), split_every)]
    return parts[0]


def _partials(pts: da.Array, camera: Any, size: Tuple[int, int], options: Dict[str, Any],
              backend: str) -> List[Any]:
    return [dask.delayed(_partial_depth, pure=True)(b, o, camera, size, options, backend)
            for b, o in _blocks(pts)]


def _camera_size(camera: Any, size: Optional[Tuple[int, int]]) -> Tuple[int, int]:
    got = size if size is not None else camera.size
    if got is None:
        raise ValueError("the camera has no image size: give size=(width, height)")
    return int(got[0]), int(got[1])


def render_depth(points: Any, camera: Any, size: Optional[Tuple[int, int]] = None, *,
                 measure: str = "z", min_depth: float = 0.0, max_depth: float = 0.0,
                 splat_radius: int = 0, empty_value: float = 0.0, index: bool = False,
                 backend: str = "cpu", split_every: int = 8) -> Union[da.Array, Tuple[da.Array, da.Array]]:
    """Camera.render_depth of the whole cloud as an (h, w) float32 dask array (and with
    index=True the (h, w) uint32 index of the point that won each pixel, DEPTH_NO_POINT
    where none): the same bytes as Camera.render_depth(points, dtype="float32") of all the
    points in one process, for any chunking. split_every: partial images combined per
    task of the reduction."""
    pts = _as_points(points)
    w, h = _camera_size(camera, size)
    options = dict(measure=measure, min_depth=min_depth, max_depth=max_depth,
                   splat_radius=splat_radius)
    reduced = _tree(_partials(pts, camera, (w, h), options, backend), max(2, split_every))

    def finish_depth(part: Partial) -> np.ndarray:
        full = _full(part, (w, h))
        if full is None:
            return np.full((h, w), np.float32(empty_value), np.float32)
        depth, winner = full
        depth[winner == DEPTH_NO_POINT] = np.float32(empty_value)
        return depth

    def finish_index(part: Partial) -> np.ndarray:
        full = _full(part, (w, h))
        return np.full((h, w), DEPTH_NO_POINT, np.uint32) if full is None else full[1]

    depth = da.from_delayed(dask.delayed(finish_depth, pure=True)(reduced), (h, w), np.float32)
    if not index:
        return depth
    winner = da.from_delayed(dask.delayed(finish_index, pure=True)(reduced), (h, w), np.uint32)
    return depth, winner


def _read_photo(source: Any, read_image: Optional[Callable[[str], np.ndarray]]) -> np.ndarray:
    if isinstance(source, (str, bytes)) or hasattr(source, "__fspath__"):
        if read_image is None:
            import cv2  # the default reader, on the worker

            image = cv2.imread(str(source), cv2.IMREAD_UNCHANGED)
            if image is None:
                raise OSError(f"{source}: cannot read the photograph")
            return image
        return read_image(source)
    return np.asarray(source)


def _colour_chunk(block: np.ndarray, normals: Optional[np.ndarray], cameras: Sequence[Any],
                  photos: Sequence[np.ndarray], depths: Sequence[Partial],
                  view_indices: Sequence[int], dtype: Any, channels: int,
                  options: Dict[str, Any], backend: str) -> Tuple[np.ndarray, ...]:
    kwargs = dict(options)
    if normals is not None:
        kwargs["normals"] = np.ascontiguousarray(normals)
    with ColorAccumulator(np.ascontiguousarray(block), dtype, channels, ctx=_context(backend),
                          **kwargs) as acc:
        for k, cam in enumerate(cameras):
            # The view's reduced image travels cropped; add_view takes the full one.
            full = _full(depths[k], _camera_size(cam, None))
            acc.add_view(view_indices[k], cam, photos[k], None if full is None else full[0])
        r = acc.result()
    return r.colors, r.views, r.view_counts, r.status


def colorize(points: Any, cameras: Sequence[Any], images: Sequence[Any], *,
             normals: Any = None, view_indices: Optional[Sequence[int]] = None,
             read_image: Optional[Callable[[str], np.ndarray]] = None,
             dtype: Any = None, channels: Optional[int] = None, backend: str = "cpu",
             split_every: int = 8, **options: Any) -> Tuple[da.Array, da.Array, da.Array, da.Array]:
    """camproj.colorize_views over a dask array of points: (colors (n, c), views (n,) uint32,
    view_counts (n,) uint32, status (n,) uint8) dask arrays (the depth images are computed
    at the call, on the current scheduler, the colouring when the arrays are), the same
    bytes as
    colorize_views(points, cameras, photographs, **options) of the whole cloud. images:
    per view a path (read on a worker by read_image, default cv2.imread(path,
    IMREAD_UNCHANGED), once per view) or an array; dtype and channels are the
    photographs' (read from the first when not given). normals: an (n, 3) dask array
    chunked as the points, for choice="frontal". options: ColorAccumulator's (choice,
    occlusion, tolerance, relative_tolerance, splat_radius, measure, interpolation,
    border, ...)."""
    pts = _as_points(points)
    if len(cameras) != len(images):
        raise ValueError(f"{len(cameras)} cameras for {len(images)} images")
    if not cameras:
        raise ValueError("no views: give at least one camera and image")
    indices = list(range(len(cameras))) if view_indices is None else [int(i) for i in view_indices]
    if len(indices) != len(cameras):
        raise ValueError(f"{len(indices)} view indices for {len(cameras)} views")
    photos = [dask.delayed(_read_photo, pure=True)(im, read_image) for im in images]
    if dtype is None or channels is None:
        first = _read_photo(images[0], read_image)
        dtype = first.dtype if dtype is None else dtype
        channels = (1 if first.ndim == 2 else first.shape[2]) if channels is None else channels
    blocks = _blocks(pts)
    # Pass 1, computed now. The chunks' boxes; which chunks each view may see (with the
    # margin the accumulator gives its tiles); each view's depth image from those chunks,
    # reduced; and which chunks hold a point that reaches the image. A chunk is coloured
    # against only the views its points reach: the others can neither colour nor hide any
    # of them.
    splat = int(options.get("splat_radius", 0))
    boxes = dask.compute(*[dask.delayed(_bounds, pure=True)(b) for b, _ in blocks])
    meets = [[box is not None and cam.may_see_box(box[0], box[1], margin=splat + 2.0)
              for cam in cameras] for box in boxes]
    depths: List[Any] = [None] * len(cameras)
    if options.get("occlusion", True):
        depth_options = dict(measure=options.get("measure", "z"), splat_radius=splat)
        partials: Dict[Tuple[int, int], Any] = {}
        for v, cam in enumerate(cameras):
            size = _camera_size(cam, None)
            for c, (b, o) in enumerate(blocks):
                if meets[c][v]:
                    partials[(c, v)] = dask.delayed(_partial_depth, pure=True)(
                        b, o, cam, size, depth_options, backend)
        reduced = [_tree([p for (c, w), p in partials.items() if w == v], max(2, split_every))
                   if any(w == v for (_, w) in partials) else None for v in range(len(cameras))]
        keys = list(partials)
        flags = [dask.delayed(lambda p: p is not None, pure=True)(partials[k]) for k in keys]
        wanted = [r for r in reduced if r is not None]
        persisted = dask.persist(*wanted, *flags)
        it = iter(persisted[:len(wanted)])
        depths = [next(it) if r is not None else None for r in reduced]
        reached = dask.compute(*persisted[len(wanted):])
        for (c, v), hit in zip(keys, reached):
            meets[c][v] = bool(hit)
    normal_blocks: List[Any] = [None] * pts.numblocks[0]
    if normals is not None:
        nrm = _as_points(normals)
        if nrm.shape != pts.shape:
            raise ValueError(f"normals are {nrm.shape}, points {pts.shape}")
        nrm = nrm.rechunk({0: pts.chunks[0]})
        normal_blocks = list(nrm.to_delayed().ravel())
    fields: List[List[da.Array]] = [[], [], [], []]
    np_dtype = np.dtype(dtype)
    for c, ((block, _), nb, m) in enumerate(zip(blocks, normal_blocks, pts.chunks[0])):
        used = [v for v in range(len(cameras)) if meets[c][v]]
        parts = dask.delayed(_colour_chunk, pure=True, nout=4)(
            block, nb, [cameras[v] for v in used], [photos[v] for v in used],
            [depths[v] for v in used], [indices[v] for v in used], np_dtype, channels, options,
            backend)
        fields[0].append(da.from_delayed(parts[0], (m, channels), np_dtype))
        fields[1].append(da.from_delayed(parts[1], (m,), np.uint32))
        fields[2].append(da.from_delayed(parts[2], (m,), np.uint32))
        fields[3].append(da.from_delayed(parts[3], (m,), np.uint8))
    colors, views, counts, status = (da.concatenate(f) for f in fields)
    return colors, views, counts, status
