"""Freed large buffers are reused: a stream of camera images does not fault in fresh pages for every one."""

from __future__ import annotations

import subprocess
import sys

import pytest

_FAULTS = """
import resource, sys
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Image
from lfo_msgs_py.memory import keep_freed_buffers
kept = sys.argv[1] == 'keep' and keep_freed_buffers()
pixels = bytes(640 * 480 * 3)
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(100):  # an image's way through rclpy: the message, its serialised form, the message received
    image = Image(height=480, width=640, encoding='bgr8', step=640 * 3)
    image.data.frombytes(pixels)
    received = deserialize_message(serialize_message(image), Image)
    del image, received
print(int(kept), resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason="glibc's malloc")
def test_a_camera_images_buffers_are_reused_instead_of_faulted_in_again() -> None:
    def faults(mode: str) -> tuple[bool, int]:
        kept, count = subprocess.run([sys.executable, '-c', _FAULTS, mode], capture_output=True, text=True,
                                     check=True).stdout.split()
        return kept == '1', int(count)

    kept, reusing = faults('keep')
    _, default = faults('default')
    pages = 640 * 480 * 3 // 4096
    assert kept
    assert default >= 100 * pages, default  # glibc's default: fresh pages for every image (about 5 buffers of it)
    assert reusing * 10 <= default, (reusing, default)
