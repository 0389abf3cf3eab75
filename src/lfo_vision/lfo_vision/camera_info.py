"""Camera calibration files in the format ROS's camera_calibration tools write.

    image_width: 640
    image_height: 480
    camera_name: overhead
    camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_model: plumb_bob
    distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
    rectification_matrix: {rows: 3, cols: 3, data: [...]}
    projection_matrix: {rows: 3, cols: 4, data: [...]}

The same file describes the real overhead camera to the ``camera`` node and the simulated one to
``maze_sim``, so a calibration done on the cell is what the simulator renders with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

__all__ = ['CalibrationError', 'CameraCalibration', 'calibration_to_msg', 'load_calibration']

_MATRICES = {'camera_matrix': (3, 3), 'rectification_matrix': (3, 3), 'projection_matrix': (3, 4)}


class CalibrationError(ValueError):
    """A calibration file that is unreadable or inconsistent."""


@dataclass(frozen=True, kw_only=True)
class CameraCalibration:
    width: int
    height: int
    name: str
    k: tuple[float, ...]
    distortion_model: str
    d: tuple[float, ...]
    r: tuple[float, ...]
    p: tuple[float, ...]


def _matrix(document: dict[str, Any], key: str, shape: tuple[int, int] | None, where: str) -> tuple[float, ...]:
    entry = document.get(key)
    if not isinstance(entry, dict) or not isinstance(entry.get('data'), list):
        raise CalibrationError(f'{where}: {key} must be {{rows, cols, data}}')
    rows, cols, data = entry.get('rows'), entry.get('cols'), entry['data']
    if shape is not None and (rows, cols) != shape:
        raise CalibrationError(f'{where}: {key} must be {shape[0]}x{shape[1]}, got {rows}x{cols}')
    if not isinstance(rows, int) or not isinstance(cols, int) or len(data) != rows * cols:
        raise CalibrationError(f'{where}: {key} has {len(data)} values for {rows}x{cols}')
    values = []
    for value in data:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise CalibrationError(f'{where}: {key} holds {value!r}, not a finite number')
        values.append(float(value))
    return tuple(values)


def load_calibration(path: str | Path) -> CameraCalibration:
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except OSError as error:
        raise CalibrationError(f'cannot read camera calibration {path}: {error.strerror}') from None
    except yaml.YAMLError as error:
        raise CalibrationError(f'{path}: not valid YAML ({error})') from None
    where = str(path)
    if not isinstance(document, dict):
        raise CalibrationError(f'{where}: expected a mapping')
    width, height = document.get('image_width'), document.get('image_height')
    if not (isinstance(width, int) and isinstance(height, int) and width > 0 and height > 0):
        raise CalibrationError(f'{where}: image_width and image_height must be positive integers')
    matrices = {key: _matrix(document, key, shape, where) for key, shape in _MATRICES.items()}
    d = _matrix(document, 'distortion_coefficients', None, where)
    k = matrices['camera_matrix']
    if not (k[0] > 0 and k[4] > 0 and k[8] == 1.0):
        raise CalibrationError(f'{where}: camera_matrix needs positive fx, fy and a last entry of 1')
    return CameraCalibration(width=width, height=height, name=str(document.get('camera_name', 'camera')), k=k,
                             distortion_model=str(document.get('distortion_model', 'plumb_bob')), d=d,
                             r=matrices['rectification_matrix'], p=matrices['projection_matrix'])


def calibration_to_msg(calibration: CameraCalibration, *, frame_id: str) -> Any:
    """A sensor_msgs/CameraInfo for the calibration (stamp it with each image)."""
    from sensor_msgs.msg import CameraInfo

    info = CameraInfo(width=calibration.width, height=calibration.height,
                      distortion_model=calibration.distortion_model)
    info.header.frame_id = frame_id
    info.k, info.r, info.p = list(calibration.k), list(calibration.r), list(calibration.p)
    info.d = list(calibration.d)
    return info
