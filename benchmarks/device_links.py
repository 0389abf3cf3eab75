"""How fast the maze driver answers its board, over each device link: STATUS out, COMMAND back.

    source scripts/env.sh && python benchmarks/device_links.py

The simulator's emulated board (a pseudo terminal, a UDP peer on 127.0.0.1) sends a STATUS frame
240 times a second; the driver's link supervisor decodes it on its own thread, runs the driver core
(levelling, the position loop) and writes the COMMAND back. Measured at the board's end, from
writing the frame to reading the whole answer: what the real board would wait. Goal: a fraction of
a millisecond (the board period is 4.2 ms).
"""

from __future__ import annotations

import select
import statistics
import tempfile
import time
from pathlib import Path

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.devices.link import link_from_address
from lfo_primitives_ros.devices.supervisor import LinkSupervisor, Send
from lfo_primitives_ros.maze.board_protocol import BOARD_FORMAT, BoardStatus, Frame, StatusFlags, encode_status
from lfo_primitives_ros.maze.driver import DriverParams, MazeDriverCore
from lfo_sim_bridge.device_link import EmulatedPeer, PtyLink, UdpPeer

FRAMES = 1200
PERIOD_S = 1 / 240


def _answer_times(peer: EmulatedPeer) -> list[float]:
    core = MazeDriverCore(DriverParams())
    core.start_levelling()  # the busiest state: a level estimate and a position loop every frame

    def handle(frame: Frame, send: Send) -> None:
        if isinstance(frame, BoardStatus):
            send(core.on_status(frame))

    supervisor = LinkSupervisor(link_from_address(peer.address, baud_rate=921600), BOARD_FORMAT, handle=handle)
    supervisor.start()
    decoder = FrameDecoder(BOARD_FORMAT)
    times: list[float] = []
    try:
        for seq in range(FRAMES + 100):  # the first 100 are warm-up (and let a UDP peer hear the driver)
            status = BoardStatus(seq, round(seq * PERIOD_S * 1e6), StatusFlags.ZEROED, seq, -seq, 0, 0, 1e-3, -1e-3)
            started = time.perf_counter()
            peer.write(encode_status(status))
            answered = False
            deadline = started + 10 * PERIOD_S
            while not answered and time.perf_counter() < deadline:
                fd = peer.fileno()
                if fd is not None:
                    select.select([fd], [], [], PERIOD_S)
                answered = any(getattr(frame, 'answers', None) == seq for frame in decoder.feed(peer.read()))
            if answered and seq >= 100:
                times.append(time.perf_counter() - started)
            time.sleep(max(0.0, started + PERIOD_S - time.perf_counter()))
    finally:
        supervisor.stop()
        peer.close()
    return times


def main() -> None:
    print(f"{'link':>8}  {'answered':>8}  {'median ms':>9}  {'p99 ms':>7}  {'max ms':>7}")
    with tempfile.TemporaryDirectory() as folder:
        for name, peer in (('serial', PtyLink(Path(folder) / 'board')), ('udp', UdpPeer('127.0.0.1', 0))):
            times = sorted(_answer_times(peer))
            if not times:
                print(f'{name:>8}  {0:>8}')
                continue
            print(f'{name:>8}  {len(times):>4}/{FRAMES}  {statistics.median(times) * 1e3:9.3f}  '
                  f'{times[int(0.99 * (len(times) - 1))] * 1e3:7.3f}  {times[-1] * 1e3:7.3f}')


if __name__ == '__main__':
    main()
