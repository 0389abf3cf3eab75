"""Board variants: the shipped files load, bad ones are refused naming the key, and each difference acts on the board."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from lfo_primitives_ros.maze.driver import Mode
from lfo_primitives_ros.maze.layout import Hole, Layout, ReferencePath, Wall
from lfo_sim_bridge.maze.board import BoardParams, TiltMotor
from lfo_sim_bridge.maze.cell import CameraError, CellParams
from lfo_sim_bridge.maze.in_process import InProcessMaze
from lfo_sim_bridge.maze.physics import GRAVITY, MarbleParams, MarbleState
from lfo_sim_bridge.maze.variant import NOMINAL, VariantError, load_variant, variant_from_values
from support.ros_graph import REPO_ROOT

VARIANTS = sorted((REPO_ROOT / 'config/maze/variants').glob('*.yaml'))
OPEN = Layout(
    name='open', source=None, width=1.0, height=1.0, marble_radius=0.0064,
    walls=(Wall(-0.5, -0.5, 0.5, -0.49), Wall(-0.5, 0.49, 0.5, 0.5), Wall(-0.5, -0.5, -0.49, 0.5), Wall(0.49, -0.5, 0.5, 0.5)),
    holes=(), markers=((0, 0),) * 4, start=(0.0, 0.0), goal=Hole(-0.4, -0.4, 0.01),
    path=ReferencePath([(0.0, 0.0), (-0.4, -0.4)]), demonstrations=(),
)


def _file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'variant.yaml'
    path.write_text('maze_sim:\n  ros__parameters:\n    variant:\n' + body)
    return path


def test_at_least_five_documented_variants_ship_each_unlike_the_nominal_board() -> None:
    assert len(VARIANTS) >= 5
    for path in VARIANTS:
        variant = load_variant(path)
        assert variant.cell != CellParams(), path
        assert path.read_text().startswith('# Board variant:') and 'Range' in path.read_text(), path
    assert len({load_variant(path).name for path in VARIANTS}) == len(VARIANTS)


@pytest.mark.parametrize(('body', 'message'), [
    ('      name: x\n      description: y\n      board:\n        backlash: 0.004\n',
     'unknown variant parameter(s) variant.board.backlash'),
    ('      name: x\n      board:\n        backlash_rad: 0.004\n', "'variant.description' is missing"),
    ('      name: x\n      description: y\n      board:\n        backlash_rad: 0\n', 'not a floating-point number'),
    ('      name: x\n      description: y\n      marble:\n        restitution: 1.5\n', 'outside [0.0, 1.0]'),
    ('      name: x\n      description: y\n      board:\n        level_bias_rad: [0.003]\n', 'expected two numbers'),
    ('      name: x\n      description: y\n    dynamics_noise: 1.0\n', 'only variant.* parameters, not dynamics_noise'),
])
def test_a_bad_variant_file_is_refused_naming_the_file_and_the_key(tmp_path: Path, body: str, message: str) -> None:
    path = _file(tmp_path, body)
    with pytest.raises(VariantError) as error:
        load_variant(path)
    assert message in str(error.value) and str(path) in str(error.value)


def test_a_file_that_is_no_variant_says_what_it_expected(tmp_path: Path) -> None:
    path = tmp_path / 'sim.yaml'
    path.write_text('maze_sim:\n  ros__parameters:\n    seed: 3\n')
    with pytest.raises(VariantError, match='not a variant file'):
        load_variant(path)
    with pytest.raises(VariantError, match='cannot read'):
        load_variant(tmp_path / 'missing.yaml')


def test_unset_values_stay_nominal_over_the_given_base() -> None:
    base = CellParams(marble=MarbleParams(acceleration_noise=1.0))
    variant = variant_from_values({'variant.name': 'v', 'variant.description': 'd',
                                   'variant.marble.restitution': 0.15}, base=base)
    assert variant.cell == dataclasses.replace(base, marble=dataclasses.replace(base.marble, restitution=0.15))
    assert NOMINAL.cell == CellParams()


def _levelled(cell: CellParams) -> InProcessMaze:
    maze = InProcessMaze(OPEN, seed=1, cell=cell)
    maze.level()
    maze.set_mode(Mode.AGENT)
    maze.driver.command_tilt(0.0, 0.0)
    maze.cell.start_game()
    return maze


def test_a_level_sensor_bias_leaves_the_levelled_board_tilted_and_a_marble_rolls_on_it() -> None:
    free = MarbleParams(rolling_resistance=0.0, static_resistance=0.0)
    rolls = {}
    for bias in (0.0, 0.003):
        maze = _levelled(CellParams(marble=free, board=BoardParams(level_bias_rad=(bias, 0.0))))
        assert maze.cell.board.tilt[0] == pytest.approx(-bias, abs=4e-4)  # the driver levelled to the sensor's zero
        assert maze.driver.tilt[0] == pytest.approx(0.0, abs=4e-4)  # and believes the board level
        start = maze.cell.physics.y
        for _ in range(240):  # one second
            maze.driver.command_tilt(0.0, 0.0)
            maze.step()
        rolls[bias] = maze.cell.physics.y - start
    assert abs(rolls[0.0]) < 0.002
    assert rolls[0.003] == pytest.approx(0.5 * 5 / 7 * GRAVITY * math.sin(0.003), rel=0.3)  # about 1 cm


def test_backlash_leaves_the_board_behind_until_the_motor_takes_up_the_play() -> None:
    motor = TiltMotor(BoardParams(backlash_rad=0.004, deadband=0.0), 0.0)
    for _ in range(200):  # forward: the board follows half the play behind
        motor.step(0.2, 1 / 240)
    assert motor.tilt == pytest.approx(motor.angle - 0.002)
    turned = motor.angle
    while motor.angle > turned - 0.003:  # back by less than the play: the board stays where it was
        motor.step(-0.2, 1 / 240)
    assert motor.tilt == pytest.approx(turned - 0.002)
    while motor.angle > turned - 0.01:
        motor.step(-0.2, 1 / 240)
    assert motor.tilt == pytest.approx(motor.angle + 0.002)


def test_slower_motors_follow_a_step_later() -> None:
    def rate_after(params: BoardParams) -> float:
        motor = TiltMotor(params, 0.0)
        for _ in range(12):  # 50 ms
            motor.step(1.0, 1 / 240)
        return motor.rate
    assert rate_after(BoardParams(time_constant_s=0.08)) < 0.6 * rate_after(BoardParams())


def test_a_camera_error_moves_the_marble_the_agent_sees_not_the_marble() -> None:
    error = CameraError(offset_m=(0.002, -0.0015), scale_error=0.01, rotation_rad=0.004)
    seen = error.seen(MarbleState(0.1, 0.0, 0.1, 0.0))
    assert (seen.x, seen.y) == pytest.approx((0.101 + 0.002, 0.101 * math.sin(0.004) - 0.0015), abs=1e-5)
    assert (seen.vx, seen.vy) == pytest.approx((0.101, 0.101 * math.sin(0.004)), abs=1e-5)
    maze = _levelled(CellParams(camera=error))
    assert maze.cell.seen_marble() == error.seen(maze.cell.physics.state) != maze.cell.physics.state
    assert CameraError().seen(maze.cell.physics.state) == maze.cell.physics.state


def test_another_marble_rests_its_own_radius_from_a_wall() -> None:
    for radius in (0.0, 0.0079):
        maze = _levelled(CellParams(marble=MarbleParams(radius_m=radius)))
        maze.cell.physics.place(0.0, -0.486)  # pressed into the wall: pushed out to rest against it
        maze.cell.physics.advance((0.0, 0.0), (0.0, 0.0), 5)
        assert maze.cell.physics.y == pytest.approx(-0.49 + (radius or OPEN.marble_radius), abs=1e-6)
