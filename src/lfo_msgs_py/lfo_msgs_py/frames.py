"""Coordinate frames and joint names shared by every node (REP 103 axes, REP 105 naming).

``board``: the maze board's surface. Origin at the board's centre, x along the long side towards the
    right as the player sees it, y along the short side away from the player, z up out of the
    surface (right-handed, REP 103). Marble positions are metres in this frame; it tilts with the
    board, so a marble at rest on a level board keeps its coordinates as the board tilts.
``table``: the air hockey table's surface, origin at its centre, x towards the opponent's goal,
    y to the robot's left, z up.
``camera_optical_frame``: REP 103 optical convention (z forward out of the lens, x right, y down),
    the frame ``/camera/image_raw`` and ``/camera/camera_info`` are stamped with.

Board tilt is measured by two joints: ``board_tilt_x`` is the rotation of the board about the
board's x axis and ``board_tilt_y`` about its y axis, in radians, right-handed, zero when level.
A positive ``board_tilt_x`` raises the +y edge, so a marble accelerates towards -y; a positive
``board_tilt_y`` lowers the +x edge, so a marble accelerates towards +x.
"""

from __future__ import annotations

__all__ = [
    'BOARD',
    'BOARD_TILT_JOINTS',
    'CAMERA_OPTICAL',
    'KNOB_JOINTS',
    'TABLE',
]

BOARD = 'board'
TABLE = 'table'
CAMERA_OPTICAL = 'camera_optical_frame'

BOARD_TILT_JOINTS: tuple[str, str] = ('board_tilt_x', 'board_tilt_y')
"""Joint names on ``/maze/joint_states`` (encoders) and in tilt commands, in command order."""

KNOB_JOINTS: tuple[str, str] = ('knob_x', 'knob_y')
"""Joint names on ``/maze/knobs``: the knob that tilts the board about x, then the one about y."""
