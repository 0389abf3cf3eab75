"""How many 640x480 bgr8 images at 60 Hz reach another process, with and without the DDS profile.

    source scripts/env.sh && python benchmarks/image_transport.py [--seconds 20]

A publisher process sends camera-sized images on /camera/image_raw with sensor-data QoS (what the
camera and the simulation bridge will do); a subscriber process counts what arrives and how late.
The run is repeated with Fast DDS defaults and with config/dds/fastdds_profile.xml, and prints
frames sent, received, lost, longest gap and latency (stamp to callback, same machine clock).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

PROFILE = Path(__file__).resolve().parents[1] / 'config' / 'dds' / 'fastdds_profile.xml'
WIDTH, HEIGHT, RATE_HZ = 640, 480, 60.0


def _subscriber() -> None:
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from sensor_msgs.msg import Image

    from lfo_msgs_py.ros.qos import qos_profile
    from lfo_msgs_py.topics import CAMERA_IMAGE

    rclpy.init()
    node = rclpy.create_node('image_sink')
    stamps: list[int] = []
    latencies: list[float] = []

    def on_image(msg: Image) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        latencies.append((time.time_ns() - stamp) / 1e6)
        stamps.append(stamp)

    node.create_subscription(Image, CAMERA_IMAGE.name, on_image, qos_profile(CAMERA_IMAGE))
    print('ready', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    print(json.dumps({'stamps': stamps, 'latencies_ms': latencies}), flush=True)


def _publish(seconds: float, next_frame: Callable[[], np.ndarray] | None = None) -> int:
    """Publishes at RATE_HZ for ``seconds``: one fixed image, or each time the one ``next_frame`` makes (a renderer)."""
    import numpy as np
    import rclpy
    from sensor_msgs.msg import Image

    from lfo_msgs_py.codecs import stamp_to_msg
    from lfo_msgs_py.ros.qos import qos_profile
    from lfo_msgs_py.topics import CAMERA_IMAGE

    rclpy.init()
    node = rclpy.create_node('image_source')
    publisher = node.create_publisher(Image, CAMERA_IMAGE.name, qos_profile(CAMERA_IMAGE))
    deadline = time.monotonic() + 10
    while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)  # let discovery settle on both sides
    def message(frame: np.ndarray) -> Image:
        msg = Image(height=HEIGHT, width=WIDTH, encoding='bgr8', step=WIDTH * 3)
        msg.header.frame_id = 'camera_optical_frame'
        msg.data.frombytes(frame.data)
        return msg

    msg = message(np.random.default_rng(0).integers(0, 255, (HEIGHT, WIDTH, 3), dtype=np.uint8))
    sent, start = 0, time.monotonic()
    while time.monotonic() - start < seconds:
        if next_frame is not None:
            msg = message(next_frame())
        msg.header.stamp = stamp_to_msg(time.time_ns())
        publisher.publish(msg)
        sent += 1
        time.sleep(max(0.0, start + sent / RATE_HZ - time.monotonic()))
    node.destroy_node()
    rclpy.shutdown()
    return sent


def _run(seconds: float, profile: Path | None, script: str = __file__) -> dict[str, float]:
    """One publisher and one subscriber process; ``script`` is run as both (``--role``), this file or one reusing it."""
    env = dict(os.environ)
    env.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)
    if profile is not None:
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(profile)
    sink = subprocess.Popen([sys.executable, script, '--role', 'subscriber'], env=env,
                            stdout=subprocess.PIPE, text=True)
    assert sink.stdout is not None
    sink.stdout.readline()
    source = subprocess.run([sys.executable, script, '--role', 'publisher', '--seconds', str(seconds)],
                            env=env, capture_output=True, text=True, check=True)
    time.sleep(0.5)
    sink.send_signal(signal.SIGINT)
    result = json.loads(sink.stdout.read().strip().splitlines()[-1])
    sink.wait(10)
    sent = int(source.stdout.strip().splitlines()[-1])
    stamps = sorted(set(result['stamps']))
    gaps = [(b - a) / 1e6 for a, b in itertools.pairwise(stamps)]
    latencies = sorted(result['latencies_ms'])
    return {
        'sent': sent,
        'received': len(stamps),
        'lost_percent': 100.0 * (sent - len(stamps)) / sent,
        'longest_gap_ms': max(gaps, default=float('nan')),
        'latency_p50_ms': statistics.median(latencies) if latencies else float('nan'),
        'latency_p99_ms': latencies[int(0.99 * (len(latencies) - 1))] if latencies else float('nan'),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=20.0)
    parser.add_argument('--role', choices=['subscriber', 'publisher'], help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role == 'subscriber':
        _subscriber()
        return
    if args.role == 'publisher':
        print(_publish(args.seconds))
        return
    os.environ.setdefault('ROS_DOMAIN_ID', '101')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    print(f'{WIDTH}x{HEIGHT} bgr8 at {RATE_HZ:g} Hz for {args.seconds:g} s, publisher and subscriber in separate processes')
    print(f"{'transport':<22}{'sent':>7}{'received':>10}{'lost %':>8}{'longest gap ms':>16}{'p50 ms':>8}{'p99 ms':>8}")
    for label, profile in (('Fast DDS defaults', None), ('project DDS profile', PROFILE)):
        r = _run(args.seconds, profile)
        print(f"{label:<22}{r['sent']:>7}{r['received']:>10}{r['lost_percent']:>8.1f}{r['longest_gap_ms']:>16.1f}"
              f"{r['latency_p50_ms']:>8.2f}{r['latency_p99_ms']:>8.2f}")


if __name__ == '__main__':
    main()
