"""Keep freed large buffers in the process for reuse instead of handing them back to the system.

glibc's malloc serves a large request (above 128 KiB at first, a threshold it moves with what is
freed) from fresh pages of a new mapping, and every 4 KiB written then costs a page fault. A camera
image is several such buffers on its way through DDS and rclpy (the message, its serialised form,
the message received, its Python ``data``), each allocated and freed at 60 Hz: 100 640x480 bgr8
images through rclpy's serialisation and back faulted 111,716 pages by default and 2,908 with freed
memory kept. Between two processes a frame took a median 4.1 ms from publish to callback (and about
8 % were dropped on the way); with freed memory kept 1.3 ms, none dropped. The process then keeps
some tens of MiB it has used, which a robot PC can spare; without glibc's ``mallopt`` nothing changes.
"""

from __future__ import annotations

import ctypes

__all__ = ['keep_freed_buffers']

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD_BYTES = 16 * 1024 * 1024
"""Requests above this still get their own mapping (glibc allows at most 32 MiB)."""
TRIM_THRESHOLD_BYTES = 128 * 1024 * 1024
"""Free memory at the heap's top is handed back only beyond this."""


def keep_freed_buffers() -> bool:
    """Make malloc reuse freed large buffers for the rest of the process; whether the C library allowed it."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) and bool(mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
