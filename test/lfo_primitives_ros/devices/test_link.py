"""Both device links, tested the same way: a driver's link and supervisor against the simulator's emulated peer.

Every test runs over the serial line (a pseudo terminal) and over UDP on 127.0.0.1, with a small
datagram protocol on the shared framing (:mod:`support.devices`); the device sends DATA
frames, the driver acknowledges each with its payload reversed. Time is a
clock the test advances, so timeouts are decided by what the test did, not by how busy the machine is;
every loop is bounded and ends by itself.
"""

from __future__ import annotations

import dataclasses
import select
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from lfo_primitives_ros.devices.framing import FrameDecoder
from lfo_primitives_ros.devices.link import LinkLost, SerialLink, UdpLink, link_from_address
from lfo_primitives_ros.devices.supervisor import LinkParams, LinkSupervisor, Send
from lfo_sim_bridge.device_link import EmulatedPeer, PtyLink, UdpPeer, peer_from_address
from support.devices import ACK, DATA, PROTOCOL, Message, free_udp_port

PARAMS = LinkParams(timeout_s=0.1, reconnect_period_s=0.5)
WAIT_S = 0.05
"""The longest one supervisor turn waits for data (wall time): it returns as soon as data is there."""


class Clock:
    """Time as the supervisor sees it, moved on only by the test."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@dataclass
class Rig:
    """A driver's supervised link and the emulated device at its other end."""

    peer: EmulatedPeer
    supervisor: LinkSupervisor[Message]
    clock: Clock
    received: list[bytes] = field(default_factory=list)
    events: list[tuple[str, bool]] = field(default_factory=list)
    replies: FrameDecoder[Message] = field(default_factory=lambda: FrameDecoder(PROTOCOL))
    sent: int = 0

    def send(self, payload: bytes, seq: int | None = None) -> bytes:
        """One DATA frame from the device (its own sequence number, unless given)."""
        frame = PROTOCOL.encode(DATA, payload, self.sent if seq is None else seq)
        self.sent += 1
        self.peer.write(frame)
        return frame

    def connect(self) -> None:
        """Open the driver's link and let the device hear from it (a UDP device learns whom to answer)."""
        self.supervisor.poll(0)
        assert self.supervisor.link.connected
        self.peer.read()

    def deliver(self, count: int) -> None:
        """Turn the supervisor until ``count`` frames in all have arrived (or 200 turns found no more)."""
        for _ in range(200):
            if self.supervisor.frames >= count:
                return
            self.supervisor.poll(WAIT_S)

    def drain(self) -> None:
        """Turn the supervisor until a turn finds nothing more (at most 200 turns)."""
        for _ in range(200):
            before = self.supervisor.frames
            self.supervisor.poll(WAIT_S)
            if self.supervisor.frames == before:
                return

    def acknowledged(self) -> list[bytes]:
        return [payload for _, payload in self.replies.feed(self.peer.read())]


@pytest.fixture(params=['serial', 'udp'])
def rig(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Rig]:
    peer: EmulatedPeer = PtyLink(tmp_path / 'device') if request.param == 'serial' else UdpPeer('127.0.0.1', 0)
    clock = Clock()
    holder: list[Rig] = []

    def handle(message: Message, send: Send) -> None:
        send(PROTOCOL.encode(ACK, message[1][::-1]))
        holder[0].received.append(message[1])

    supervisor = LinkSupervisor(
        link_from_address(peer.address, baud_rate=921600), PROTOCOL, handle=handle, params=PARAMS, clock=clock,
        on_up=lambda: holder[0].events.append(('up', True)),
        on_down=lambda reason, was_up: holder[0].events.append(('down', was_up)))
    holder.append(Rig(peer=peer, supervisor=supervisor, clock=clock))
    try:
        yield holder[0]
    finally:
        supervisor.stop()
        peer.close()


def test_frames_round_trip_through_the_link_and_the_device(rig: Rig) -> None:
    rig.connect()
    payloads = [bytes(range(n % 40)) + b'\x00' * (n // 10) for n in range(60)]  # 0 to 44 bytes, some empty
    for payload in payloads:
        rig.send(payload)
    rig.deliver(len(payloads))
    assert rig.received == payloads
    assert rig.supervisor.up and rig.events == [('up', True)]
    decoder = rig.supervisor.decoder
    assert (decoder.dropped, decoder.sequence.lost, decoder.sequence.late) == (0, 0, 0)
    acknowledged: list[bytes] = []
    for _ in range(100):  # each answer went out the moment its frame was decoded
        if len(acknowledged) == len(payloads):
            break
        select.select([rig.peer.fileno()], [], [], WAIT_S)
        acknowledged += rig.acknowledged()
    assert acknowledged == [payload[::-1] for payload in payloads]


def test_corrupted_frames_are_rejected_by_the_crc_and_counted(rig: Rig) -> None:
    rig.connect()
    good = []
    for n in range(30):
        payload = bytes([n % 32] * 8)
        if n % 3 == 1:  # one flipped bit in the payload of every third frame: only the CRC can tell
            frame = bytearray(PROTOCOL.encode(DATA, payload, rig.sent))
            frame[PROTOCOL.payload_at + 3] ^= 0x04
            rig.sent += 1
            rig.peer.write(bytes(frame))
        else:
            rig.send(payload)
            good.append(payload)
    rig.deliver(len(good))
    assert rig.received == good
    decoder = rig.supervisor.decoder
    assert decoder.crc_errors == 10
    assert decoder.sequence.lost == 10  # and their numbers are missing from the sequence
    assert rig.supervisor.up


def test_lost_late_and_repeated_frames_are_counted(rig: Rig) -> None:
    rig.connect()
    order = [*range(10), 13, 14, 11, 15, 14, 16, 17]  # 10 and 12 never come, 11 comes late, 14 twice
    for seq in order:
        rig.send(seq.to_bytes(2, 'little'), seq=seq)
    rig.deliver(len(order))
    assert [int.from_bytes(p, 'little') for p in rig.received] == order  # counted, not filtered: the protocol decides
    sequence = rig.supervisor.decoder.sequence
    assert (sequence.lost, sequence.late, sequence.repeated) == (2, 1, 1)


def test_a_quiet_link_shorter_than_the_timeout_is_not_lost(rig: Rig) -> None:
    rig.connect()
    rig.send(b'first')
    rig.deliver(1)
    for _ in range(4):  # 4 x 0.9 timeout of silence, a frame between each
        rig.clock.now += 0.9 * PARAMS.timeout_s
        rig.supervisor.poll(0)
        assert rig.supervisor.up
        rig.send(b'again')
        rig.deliver(rig.sent)
    assert rig.events == [('up', True)]
    assert len(rig.received) == 5


def test_a_dropped_link_is_lost_within_the_timeout_and_reconnects_without_a_restart(rig: Rig) -> None:
    rig.connect()
    rig.send(b'before')
    rig.deliver(1)
    assert rig.supervisor.up
    rig.peer.unplug()  # the cable is pulled, or the network drops
    rig.send(b'into the void')
    rig.clock.now += PARAMS.timeout_s * 1.01
    rig.supervisor.poll(WAIT_S)
    assert not rig.supervisor.up
    assert rig.events == [('up', True), ('down', True)]
    assert not rig.supervisor.link.connected
    # Closed until the reconnect period has passed, then tried again; nothing changes while the device is away.
    rig.clock.now += PARAMS.reconnect_period_s * 0.9
    rig.supervisor.poll(0)
    assert not rig.supervisor.link.connected
    for _ in range(3):
        rig.clock.now += PARAMS.reconnect_period_s + PARAMS.timeout_s * 1.01
        rig.supervisor.poll(0)
        rig.peer.read()
        rig.supervisor.poll(0)
    assert not rig.supervisor.up and len(rig.events) == 2  # one outage, reported once
    assert rig.supervisor.figures()['outages'] == 1
    rig.peer.plug()
    for _ in range(20):  # the supervisor reopens; the device hears from it and talks again
        rig.clock.now += PARAMS.reconnect_period_s
        rig.supervisor.poll(0)
        rig.peer.read()
        rig.send(b'after')
        rig.supervisor.poll(WAIT_S)
        if rig.supervisor.up:
            break
    assert rig.events == [('up', True), ('down', True), ('up', True)]
    assert rig.received[0] == b'before' and rig.received[-1] == b'after'
    assert b'into the void' not in rig.received


def test_no_device_is_reported_once_and_tried_again_and_again(rig: Rig) -> None:
    rig.peer.close()  # nothing at the address: no device file, or no socket on the port
    for _ in range(5):
        rig.supervisor.poll(WAIT_S)
        rig.supervisor.poll(WAIT_S)
        rig.clock.now += PARAMS.reconnect_period_s + PARAMS.timeout_s * 1.01
    assert rig.events == [('down', False)]
    assert not rig.supervisor.up and rig.supervisor.reason
    assert rig.supervisor.figures()['outages'] == 0  # never up: nothing was lost


def test_a_link_thread_asked_for_a_real_time_priority_gets_it_or_says_why(rig: Rig) -> None:
    """The link keeps running either way: on the normal scheduler when the right to SCHED_FIFO is missing."""
    supervisor = LinkSupervisor(rig.supervisor.link, PROTOCOL, handle=lambda message, send: None,
                                params=dataclasses.replace(PARAMS, priority=10))
    supervisor.start()
    try:
        for _ in range(200):
            if supervisor.scheduling != 'normal':
                break
            time.sleep(0.005)
        scheduling = str(supervisor.figures()['scheduling'])
        assert scheduling == 'SCHED_FIFO 10' or scheduling.startswith('normal (SCHED_FIFO 10 refused')
    finally:
        supervisor.stop()
    with pytest.raises(ValueError, match='priority'):
        LinkParams(priority=100)


def test_a_burst_from_the_device_neither_blocks_nor_loses_count(rig: Rig) -> None:
    rig.connect()
    burst = 3000  # more than the pseudo terminal's and the socket's buffers hold: some are dropped
    for n in range(burst):
        rig.send(n.to_bytes(4, 'little') * 4)
    rig.drain()  # what the buffers held
    rig.send(b'last')  # the first after the burst: its number shows how many went missing
    rig.deliver(rig.supervisor.frames + 1)
    sequence = rig.supervisor.decoder.sequence
    assert rig.received[-1] == b'last'
    assert len(rig.received) + sequence.lost == burst + 1
    assert sequence.late == sequence.repeated == 0
    assert len(rig.received) > 10  # the buffers held some


def test_a_burst_from_the_driver_never_blocks_it(rig: Rig) -> None:
    rig.connect()
    link = rig.supervisor.link
    burst = 3000
    for n in range(burst):  # nobody reads at the device's end meanwhile
        link.write(PROTOCOL.encode(DATA, n.to_bytes(4, 'little') * 4, n))
    decoder = FrameDecoder(PROTOCOL)
    arrived = [int.from_bytes(payload[:4], 'little') for _, payload in decoder.feed(rig.peer.read())]
    assert 10 < len(arrived) < burst  # what the buffers held; the rest was dropped, never waited for
    assert arrived == sorted(arrived)
    assert len(arrived) + decoder.sequence.lost == arrived[-1] + 1


def test_a_serial_device_is_for_one_driver_at_a_time(tmp_path: Path) -> None:
    peer = PtyLink(tmp_path / 'device')
    first, second = SerialLink(peer.address, 921600), SerialLink(peer.address, 921600)
    try:
        first.open()
        with pytest.raises(LinkLost, match='cannot open'):
            second.open()
    finally:
        first.close()
        peer.close()


def test_a_udp_peer_that_is_not_listening_is_a_lost_link() -> None:
    link = UdpLink('127.0.0.1', free_udp_port())
    try:
        link.open()  # says hello; the kernel answers "port unreachable"
        select.select([link.fileno()], [], [], 5.0)
        with pytest.raises(LinkLost, match='refused'):
            link.read()
    finally:
        link.close()


@pytest.mark.parametrize(('address', 'kind', 'name'), [
    ('/dev/ttyACM0', SerialLink, '/dev/ttyACM0'),
    ('udp://127.0.0.1:9000', UdpLink, 'udp://127.0.0.1:9000'),
    ('udp://[::1]:9000', UdpLink, 'udp://[::1]:9000'),
    ('udp://localhost:9000', UdpLink, 'udp://localhost:9000'),
])
def test_the_address_chooses_the_link(address: str, kind: type, name: str) -> None:
    link = link_from_address(address, baud_rate=921600)
    assert isinstance(link, kind) and link.name == name


@pytest.mark.parametrize('address', ['udp://127.0.0.1', 'udp://127.0.0.1:x', 'udp://:9000', 'udp://127.0.0.1:0',
                                     'udp://127.0.0.1:9000/board', 'udp:127.0.0.1:9000'])
def test_a_malformed_udp_address_is_refused(address: str) -> None:
    with pytest.raises(ValueError, match='UDP'):
        link_from_address(address, baud_rate=921600)


def test_an_emulated_device_stays_on_this_machine() -> None:
    with pytest.raises(ValueError, match='loopback'):
        peer_from_address('udp://192.0.2.1:9000')
    peer = peer_from_address('udp://127.0.0.1:0')
    try:
        assert isinstance(peer, UdpPeer) and peer.address.startswith('udp://127.0.0.1:') and not peer.address.endswith(':0')
    finally:
        peer.close()
