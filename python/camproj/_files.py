"""Calibration and rig files as typed objects over the C readers and writers."""
from __future__ import annotations

import dataclasses
import os
from typing import Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _camproj
from ._camproj import Camera, Extrinsics

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]


@dataclasses.dataclass(frozen=True)
class Calibration:
    """What a calibration file holds (OpenCV YAML/JSON, ROS, COLMAP).

    ``camera`` is the camera with the identity pose; ``views`` one Camera per extrinsic
    view of the file (cv2.calibrateCamera's rvecs/tvecs); ``size`` (width, height) or None;
    ``rectification`` ROS's R (3, 3) or None; ``projection`` ROS's P (3, 4) or None;
    ``board`` the target's inner corners (w, h) or None, ``square_size`` in world units
    (0: unknown).
    """

    camera: Camera
    views: List[Camera]
    size: Optional[Tuple[int, int]]
    rectification: Optional[npt.NDArray[np.float64]]
    projection: Optional[npt.NDArray[np.float64]]
    camera_name: str
    camera_id: int
    board: Optional[Tuple[int, int]]
    square_size: float

    def to_bytes(self, format: str) -> bytes:
        """The file of ``format`` (camproj.CALIBRATION_FORMATS) holding the camera's
        intrinsics, lens and size."""
        return _camproj._calibration_to_bytes(self.camera, format)

    def write(self, path: PathLike, format: str = "auto") -> None:
        """Writes the camera as write_calibration does."""
        write_calibration(path, self.camera, format)


def _calibration(d: dict) -> Calibration:
    return Calibration(**d)


def read_calibration(path: PathLike, format: str = "auto") -> Calibration:
    """Reads an OpenCV YAML/JSON, ROS or COLMAP calibration file (format 'auto': from its
    content). Errors: camproj.FileError, camproj.ParseError naming the file and line."""
    return _calibration(_camproj._read_calibration(path, format))


def calibration_from_bytes(data: bytes, format: str = "auto", name: Optional[str] = None) -> Calibration:
    """As read_calibration from the file's bytes; ``name`` names it in messages."""
    return _calibration(_camproj._calibration_from_bytes(data, format, name))


def write_calibration(path: PathLike, camera: Union[Camera, Calibration], format: str = "auto") -> None:
    """Writes a perspective camera's intrinsics, lens and size (format from the extension:
    .yml/.yaml OpenCV YAML, .json OpenCV JSON, .txt COLMAP; or a name of
    camproj.CALIBRATION_FORMATS). A format that cannot hold the lens raises
    camproj.UnsupportedError."""
    if isinstance(camera, Calibration):
        camera = camera.camera
    _camproj._write_calibration(path, camera, format)


class Rig:
    """Cameras fixed to one body (a Kalibr camchain, a Basalt calibration).

    ``cameras[i]`` is a perspective Camera whose world frame is the rig's: its extrinsics
    take rig coordinates to camera i's (Kalibr's cam0 is the rig frame). A Rig is a
    sequence of its cameras.
    """

    __slots__ = ("cameras",)

    def __init__(self, cameras: Sequence[Camera]) -> None:
        self.cameras: List[Camera] = list(cameras)
        # Checked as the writers check them: perspective cameras, 1 to 16.
        _camproj._rig_relative_pose(self.cameras, 0, 0)

    def __len__(self) -> int:
        return len(self.cameras)

    def __getitem__(self, index: int) -> Camera:
        return self.cameras[index]

    def __iter__(self) -> Iterator[Camera]:
        return iter(self.cameras)

    def __repr__(self) -> str:
        return f"<camproj.Rig of {len(self.cameras)} cameras>"

    def relative_pose(self, from_camera: int, to_camera: int) -> Extrinsics:
        """Camera ``to_camera``'s pose from ``from_camera``'s frame (X_to = R X_from + t):
        the R, T stereo_rectify takes for the pair."""
        return Extrinsics(_camproj._rig_relative_pose(self.cameras, from_camera, to_camera))

    def to_bytes(self, format: str) -> bytes:
        """The rig file of ``format`` ('kalibr' or 'basalt')."""
        return _camproj._rig_to_bytes(self.cameras, format)

    def write(self, path: PathLike, format: str = "auto") -> None:
        """Writes the rig (format 'auto': .yaml/.yml Kalibr, .json Basalt)."""
        _camproj._write_rig(path, self.cameras, format)


def read_rig(path: PathLike, format: str = "auto") -> Rig:
    """Reads a Kalibr camchain.yaml or a Basalt calibration JSON (format 'auto': from the
    content)."""
    return Rig(_camproj._read_rig(path, format))


def rig_from_bytes(data: bytes, format: str = "auto", name: Optional[str] = None) -> Rig:
    """As read_rig from the file's bytes; ``name`` names it in messages."""
    return Rig(_camproj._rig_from_bytes(data, format, name))


def write_rig(path: PathLike, rig: Union[Rig, Sequence[Camera]], format: str = "auto") -> None:
    """Writes a Rig (or a sequence of cameras whose extrinsics are rig -> camera)."""
    cameras = rig.cameras if isinstance(rig, Rig) else list(rig)
    _camproj._write_rig(path, cameras, format)


@dataclasses.dataclass(frozen=True)
class PosedImage:
    """One registered image of a COLMAP sparse model (images.txt).

    ``rotation`` is the world-to-camera unit quaternion (qw, qx, qy, qz) and ``translation``
    (tx, ty, tz) the world origin in camera coordinates, so X_c = R(q) X_w + t;
    ``camera_id`` names the camera of cameras.txt, ``name`` the image's file.
    """

    image_id: int
    camera_id: int
    rotation: Tuple[float, float, float, float]
    translation: Tuple[float, float, float]
    name: str

    @property
    def extrinsics(self) -> Extrinsics:
        """The pose as Extrinsics (R of the quaternion, normalised, and t): a Camera placed
        there sees what the photograph saw."""
        return Extrinsics(_camproj._posed_image_extrinsics(self.rotation, self.translation))


# What the C module reads and writes: (image_id, camera_id, rotation, translation, name).
_PosedTuple = Tuple[int, int, Tuple[float, float, float, float], Tuple[float, float, float], str]


def _posed_images(items: List[_PosedTuple]) -> List[PosedImage]:
    return [PosedImage(*item) for item in items]


def _tuples(images: Sequence[PosedImage]) -> List[_PosedTuple]:
    return [(im.image_id, im.camera_id, im.rotation, im.translation, im.name) for im in images]


def read_posed_images(path: PathLike) -> List[PosedImage]:
    """Reads COLMAP's images.txt (the 2D points are skipped). Errors: camproj.FileError,
    camproj.ParseError naming the file and line."""
    return _posed_images(_camproj._read_posed_images(path))


def posed_images_from_bytes(data: bytes, name: Optional[str] = None) -> List[PosedImage]:
    """As read_posed_images from the file's bytes; ``name`` names it in messages."""
    return _posed_images(_camproj._posed_images_from_bytes(data, name))


def write_posed_images(path: PathLike, images: Sequence[PosedImage]) -> None:
    """Writes images.txt (empty 2D points lines); read back, every value is the same to the
    bit. A name with a blank raises ValueError (COLMAP reads a name up to a space)."""
    _camproj._write_posed_images(path, _tuples(images))


def posed_images_to_bytes(images: Sequence[PosedImage]) -> bytes:
    """The images.txt write_posed_images writes."""
    return _camproj._posed_images_to_bytes(_tuples(images))
