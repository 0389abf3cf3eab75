"""sensor_msgs/Image to a numpy bgr8 array, refusing what cannot be tracked with a reason.

Besides bgr8 and rgb8, the raw images of a colour camera's Bayer filter (``bayer_rggb8`` and the other
three layouts of sensor_msgs' image encodings), as machine-vision cameras send them, demosaiced here by
OpenCV's bilinear interpolation (0.1-0.2 ms for 640x480). Colour is then interpolated from neighbours,
which costs accuracy at the marble's edge: on the simulated camera's images of a demonstrated game,
position error median 0.20 mm against 0.08 mm from bgr8, velocity 8.3 against 2.3 mm/s (edge-aware
demosaicing did no better, VNG took 2.2 ms). A camera that can debayer on board is better set to bgr8.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np

from lfo_vision.tracker import FrameError

__all__ = ['BAYER_TO_BGR', 'image_to_bgr']

BAYER_TO_BGR = {
    'bayer_rggb8': cv2.COLOR_BayerBG2BGR,
    'bayer_bggr8': cv2.COLOR_BayerRG2BGR,
    'bayer_gbrg8': cv2.COLOR_BayerGR2BGR,
    'bayer_grbg8': cv2.COLOR_BayerGB2BGR,
}
"""The OpenCV conversion of each Bayer layout (ROS names the filter's top-left 2x2 block, OpenCV the
second row's middle pair: the names look crossed, as in cv_bridge)."""

_CHANNELS = {'bgr8': 3, 'rgb8': 3, **dict.fromkeys(BAYER_TO_BGR, 1)}


def image_to_bgr(msg: Any) -> np.ndarray:
    """The image as an HxWx3 bgr8 array (zero-copy for bgr8); FrameError for anything else."""
    channels = _CHANNELS.get(msg.encoding)
    if channels is None:
        raise FrameError('encoding', f"image encoding {msg.encoding!r} is not one of {', '.join(_CHANNELS)}")
    if msg.width == 0 or msg.height == 0 or len(msg.data) == 0:
        raise FrameError('empty', f'empty image ({msg.width}x{msg.height}, {len(msg.data)} bytes)')
    if msg.step < msg.width * channels or len(msg.data) != msg.step * msg.height:
        raise FrameError('size', f'image of {msg.width}x{msg.height} with step {msg.step} cannot hold {len(msg.data)} bytes')
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
    if channels == 1:
        if msg.width % 2 or msg.height % 2:
            raise FrameError('size', f'a {msg.encoding} image of {msg.width}x{msg.height} is not whole 2x2 filter blocks')
        return cv2.cvtColor(rows[:, :msg.width], BAYER_TO_BGR[msg.encoding])
    image = rows[:, :msg.width * 3].reshape(msg.height, msg.width, 3)
    return cv2.cvtColor(image, cv2.COLOR_RGB2BGR) if msg.encoding == 'rgb8' else image
