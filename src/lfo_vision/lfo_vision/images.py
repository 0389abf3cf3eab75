"""sensor_msgs/Image to a numpy bgr8 view, refusing what cannot be tracked with a reason."""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from lfo_vision.tracker import FrameError

__all__ = ['image_to_bgr']


def image_to_bgr(msg: Any) -> np.ndarray:
    """The image as an HxWx3 bgr8 array (zero-copy for bgr8); FrameError for anything else."""
    if msg.encoding not in ('bgr8', 'rgb8'):
        raise FrameError('encoding', f"image encoding {msg.encoding!r} is not bgr8 or rgb8")
    if msg.width == 0 or msg.height == 0 or len(msg.data) == 0:
        raise FrameError('empty', f'empty image ({msg.width}x{msg.height}, {len(msg.data)} bytes)')
    if msg.step < msg.width * 3 or len(msg.data) != msg.step * msg.height:
        raise FrameError('size', f'image of {msg.width}x{msg.height} with step {msg.step} cannot hold {len(msg.data)} bytes')
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
    image = rows[:, :msg.width * 3].reshape(msg.height, msg.width, 3)
    return cv2.cvtColor(image, cv2.COLOR_RGB2BGR) if msg.encoding == 'rgb8' else image
