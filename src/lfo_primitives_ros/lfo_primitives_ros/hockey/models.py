"""The air hockey environment models the controllers plan with, and what action generation computes from them.

The paper's section 5.1: a shot needs to know where the puck will be (its free motion and the side rims'
bounces), and what paddle velocity sends it where it should go (the paddle-puck impact, inverted). The
three models are :data:`~lfo_primitives_ros.hockey.task.MODELS`; :class:`EnvironmentModels` is what the
controllers ask of them, answered by

- :class:`ExactModels`, the simulator's own identified dynamics from the table file (the impact model the
  physics applies when a contact ends, and the air cushion's exponential decay): the "exact dynamics" agent
  the issue compares the learned one with. Noise-free: it is the noise's mean.
- :class:`LearnedModels`, locally weighted regression (:mod:`lfo_primitives_ros.framework.models`) over the
  observed impacts and free motion of the database's samples.

Both answer with a :class:`~lfo_primitives_ros.framework.models.Prediction`: value, local Jacobian, support,
and ``far`` for a query the data do not back. What is computed from them is written once over the protocol:
:func:`predict_path` (the puck's path, its rim hits, where and when it crosses a line), :func:`paddle_velocity_for`
(the impact model inverted: the paddle velocity, and the contact normal, that send the puck out as wanted) and
:func:`aim_shot` (the puck velocity out that reaches a point on a line, straight or off a side rim). Every
result carries the least support and ``far`` of the predictions it used on.

Frames and units: the table frame (REP 103, x towards the person, the robot's goal at -length/2), m, m/s, rad.
The impact's contact frame is ``task.MODELS['paddle_impact']``'s: ``n`` the unit vector from the paddle's
centre to the puck's, ``t`` = ``n`` turned +90 degrees about z.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from lfo_primitives_ros.framework.database import PrimitiveDatabase
from lfo_primitives_ros.framework.models import LocalModel, Prediction, TabulatedModel
from lfo_primitives_ros.hockey import task
from lfo_primitives_ros.hockey.puck_model import PuckBelief, TableGeometry
from lfo_primitives_ros.hockey.table import Table

__all__ = [
    'LEARNING',
    'MEASURED_RECOIL',
    'Crossing',
    'EnvironmentModels',
    'ExactModels',
    'ImpactSolution',
    'LearnedModels',
    'Learning',
    'ModelArrays',
    'PathSegment',
    'PuckPath',
    'RimHit',
    'ShotAim',
    'aim_shot',
    'describe_models',
    'impact_sample',
    'paddle_velocity_for',
    'predict_path',
    'rim_sample',
]


class EnvironmentModels(Protocol):
    """The three environment models of ``task.MODELS``, as the controllers query them."""

    def impact(self, vn_in: float, vt_in: float, paddle_vn: float, paddle_vt: float) -> Prediction:
        """paddle_impact: the puck's and the paddle's velocities in the contact frame just before -> the puck's
        ``(vn_out, vt_out)`` just after (m/s); the Jacobian is 2 x 4, over the four inputs in this order."""
        ...

    def rim(self, speed_in: float, angle_in: float) -> Prediction:
        """rim_impact: the puck's speed (m/s) and angle to a side rim (rad, 0 grazing, pi/2 head-on) before ->
        ``(speed_out, angle_out)`` after."""
        ...

    def deceleration(self, speed: float) -> Prediction:
        """free_motion: how fast a puck sliding at ``speed`` (m/s) slows, ``(deceleration,)`` in m/s^2."""
        ...


def _finite(*inputs: float) -> None:
    if not math.isfinite(sum(inputs)):  # NaN and inf carry into the sum; the learned models refuse them too
        raise ValueError(f'model inputs {list(inputs)} are not all finite')


def _exact(value: Sequence[float], jacobian: Sequence[Sequence[float]]) -> Prediction:
    return Prediction(value=np.array(value, dtype=float), jacobian=np.array(jacobian, dtype=float), support=math.inf,
                      far=False)


MEASURED_RECOIL = 0.048
"""The paddles' recoil in the simulator: the paddle's loss of normal velocity over the puck's gain, by least squares
over a 90 s game (seed 1: 35 impacts of the robot's paddle, 0.0485; 36 of the person's mallet, 0.047) and 240 runs of
the person's mallet at the puck (0.049; ``test_models.py`` checks it)."""


@dataclass(frozen=True, slots=True)
class ExactModels:
    """The simulator's identified dynamics (``lfo_sim_bridge.hockey.physics``), from the table file alone.

    When a contact ends the physics sets the puck's velocity relative to the obstacle: normal speed out =
    restitution x normal speed in (``mallet.restitution`` or ``rim.restitution``), tangential speed kept off a
    mallet (the contact is frictionless) and scaled by ``rim.tangential_retention`` off a rim; between
    impacts the air cushion damps the speed exponentially at ``puck.decay_per_s``, a deceleration
    proportional to the speed. The noise of play (``table.noise``) has these as its mean.

    The paddle recoils during the contact: the physics takes the relative normal speed in before the contact
    and adds the paddle's velocity after it, which MuJoCo's contact and the paddle's servo have slowed. That is
    not a parameter of the simulator but what its contact does, so it is not in the table file: ``recoil`` is
    the fraction of the puck's change of normal velocity the paddle loses, :data:`MEASURED_RECOIL` by default
    (0 is the release law alone, exact for the paddle's velocity at the contact's end). Without it the exact
    models send the puck out 0.14 m/s too fast on an average 2.9 m/s hit; with it the error is the noise's
    (tested). What no constant captures: the recoil's spread (the servo) and the contact's normal turning
    during the 2-3 ms contact (the tangential speed out is the puck's along the normal at the contact's end).
    With the simulator's noise off, these leave the exact impact (0.074, 0.044) m/s RMS (normal, tangential)
    from the outcomes of 300 mallet hits; a learned model sees them in its data.
    """

    table: Table
    recoil: float = MEASURED_RECOIL

    def impact(self, vn_in: float, vt_in: float, paddle_vn: float, paddle_vt: float) -> Prediction:
        _finite(vn_in, vt_in, paddle_vn, paddle_vt)
        e, rho = self.table.mallet_restitution, self.recoil
        if vn_in < paddle_vn:  # closing: the relative normal speed comes back scaled by the restitution
            # vn_out = e (pvn - vn_in) + pvn - rho (vn_out - vn_in), solved for vn_out
            return _exact((((1 + e) * paddle_vn - (e - rho) * vn_in) / (1 + rho), vt_in),
                          ((-(e - rho) / (1 + rho), 0.0, (1 + e) / (1 + rho), 0.0), (0.0, 1.0, 0.0, 0.0)))
        return _exact((paddle_vn, vt_in), ((0.0, 0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 0.0)))  # touching only: no push back

    def rim(self, speed_in: float, angle_in: float) -> Prediction:
        _finite(speed_in, angle_in)
        e, r = self.table.rim_restitution, self.table.rim_tangential_retention
        a = min(max(angle_in, 0.0), math.pi / 2)
        across, along = e * math.sin(a), r * math.cos(a)
        gain_sq = across * across + along * along
        gain = math.sqrt(gain_sq)
        d_speed_d_angle = speed_in * math.sin(a) * math.cos(a) * (e * e - r * r) / gain
        return _exact((speed_in * gain, math.atan2(across, along)), ((gain, d_speed_d_angle), (0.0, e * r / gain_sq)))

    def deceleration(self, speed: float) -> Prediction:
        _finite(speed)
        decay = self.table.puck_decay_per_s
        return _exact((decay * speed,), ((decay,),))


Vector = tuple[float, float]


def _unit(vx: float, vy: float, what: str) -> tuple[float, float]:
    norm = math.hypot(vx, vy)
    if not (math.isfinite(norm) and norm > 1e-9):
        raise ValueError(f'{what} ({vx}, {vy}) has no direction')
    return vx / norm, vy / norm


def impact_sample(*, puck_in: Vector, puck_out: Vector, paddle_velocity: Vector, normal: Vector) -> tuple[
        tuple[float, float, float, float], tuple[float, float]]:
    """One observed paddle impact as the paddle_impact model's (inputs, outputs): the table-frame velocities in
    the contact frame of ``normal`` (from the paddle's centre to the puck's). The one definition of that frame
    for whoever makes samples and whoever queries them."""
    nx, ny = _unit(*normal, 'the contact normal')
    def frame(v: Vector) -> Vector:
        return v[0] * nx + v[1] * ny, -v[0] * ny + v[1] * nx
    (vn, vt), (pn, pt), out = frame(puck_in), frame(paddle_velocity), frame(puck_out)
    return (vn, vt, pn, pt), out


def rim_sample(*, velocity_in: Vector, velocity_out: Vector, normal: Vector) -> tuple[tuple[float, float], tuple[float, float]]:
    """One observed rim impact as the rim_impact model's (inputs, outputs): speed and angle to the rim (0 grazing,
    pi/2 head-on) before and after; ``normal`` is the rim's, into the table (its sign does not matter)."""
    nx, ny = _unit(*normal, 'the rim normal')
    def speed_angle(v: Vector) -> Vector:
        across, along = abs(v[0] * nx + v[1] * ny), abs(-v[0] * ny + v[1] * nx)
        return math.hypot(across, along), math.atan2(across, along)
    return speed_angle(velocity_in), speed_angle(velocity_out)


class ModelArrays(Protocol):
    """A model's samples as arrays, N x I inputs and N x O outputs (the database's ``ModelData`` is one)."""

    @property
    def inputs(self) -> np.ndarray: ...
    @property
    def outputs(self) -> np.ndarray: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class Learning:
    """How one model is learned (:class:`~lfo_primitives_ros.framework.models.LocalModel`'s parameters), and whether
    it is answered from a table of its predictions (:class:`~lfo_primitives_ros.framework.models.TabulatedModel`)."""

    scales: tuple[float, ...]
    alpha: float = 0.5
    neighbours: int = 48
    min_support: float = 3.0
    tabulate: bool = False


LEARNING: dict[str, Learning] = {
    # Velocities within ~1 m/s of each other are alike: the impact is linear in them (restitution), so a wide
    # kernel loses nothing and averages the noise, and four inputs spread a few hundred impacts thinly (at
    # 0.5 m/s, 40 % of held-out simulated impacts were far); a 4-input linear fit needs more than 5 points.
    # Queried a few times per shot planned: directly.
    'paddle_impact': Learning(scales=(1.0, 1.0, 1.0, 1.0), min_support=6.0),
    # Linear in the speed, smooth in the angle: 0.2 rad of angle count as much as 0.5 m/s of speed. Queried at
    # every rim hit of every path predicted: tabulated, so its neighbours can fill its kernel.
    'rim_impact': Learning(scales=(0.5, 0.2), min_support=4.0, neighbours=128, tabulate=True),
    # The speed within ~0.3 m/s. Every frame between impacts is a sample (thousands), and every step of every
    # path predicted a query: tabulated, with enough neighbours for its kernel over dense data.
    'free_motion': Learning(scales=(0.3,), min_support=3.0, neighbours=256, tabulate=True),
}
"""The default learning of each of ``task.MODELS``."""


class LearnedModels:
    """The environment models learned from samples by locally weighted regression (:class:`LocalModel`, tabulated
    for the models every path queries, as ``LEARNING`` says).

    The samples need no turning to the robot's side: each model's inputs and outputs are in a frame of the
    impact itself (the contact's, the rim's) or speeds, the same for either player's impacts.
    """

    def __init__(self, models: Mapping[str, LocalModel | TabulatedModel], *, revision: int | None = None,
                 origins: Mapping[str, Mapping[str, int]] | None = None) -> None:
        """``revision`` is the database's when the samples were read (None: not from a database): a caller
        that polls the database relearns when it has changed. ``origins``: each model's samples per origin
        (observed, practice), what the models know from whom."""
        missing = [name for name in task.MODELS if name not in models]
        if missing:
            raise ValueError(f'learned models need all of {", ".join(task.MODELS)}: missing {", ".join(missing)}')
        for name, spec in task.MODELS.items():
            model = models[name]
            if model.input_count != len(spec.inputs) or model.output_count != len(spec.outputs):
                raise ValueError(f'{name}: expected {len(spec.inputs)} inputs and {len(spec.outputs)} outputs '
                                 f'({", ".join(spec.inputs)} -> {", ".join(spec.outputs)})')
        self.models = dict(models)
        self.revision = revision
        self.origins = {name: dict(counts) for name, counts in (origins or {}).items()}
        self._impact, self._rim, self._free = models['paddle_impact'], models['rim_impact'], models['free_motion']

    @classmethod
    def from_data(cls, data: Mapping[str, ModelArrays], learning: Mapping[str, Learning] = LEARNING, *,
                  revision: int | None = None, origins: Mapping[str, Mapping[str, int]] | None = None) -> LearnedModels:
        """The models of ``task.MODELS`` from each one's samples; ValueError naming a model without samples."""
        models: dict[str, LocalModel | TabulatedModel] = {}
        for name in task.MODELS:
            arrays = data.get(name)
            if arrays is None or len(arrays.inputs) == 0:
                raise ValueError(f'no samples of the {name} model to learn it from (recognise some play first)')
            how = learning[name]
            model = LocalModel(arrays.inputs, arrays.outputs, scales=how.scales, alpha=how.alpha,
                               neighbours=how.neighbours, min_support=how.min_support)
            models[name] = TabulatedModel(model) if how.tabulate else model
        return cls(models, revision=revision, origins=origins)

    @classmethod
    def from_database(cls, database: PrimitiveDatabase, learning: Mapping[str, Learning] = LEARNING) -> LearnedModels:
        """The models from the primitive database's samples, with the revision they were read at (samples of the
        three models are read one after another: the oldest revision of the three, so a change between is seen)."""
        data = {name: database.samples(name) for name in task.MODELS}
        return cls.from_data(data, learning, revision=min(d.revision for d in data.values()),
                             origins={name: Counter(d.origins) for name, d in data.items()})

    def impact(self, vn_in: float, vt_in: float, paddle_vn: float, paddle_vt: float) -> Prediction:
        return self._impact.predict((vn_in, vt_in, paddle_vn, paddle_vt))

    def rim(self, speed_in: float, angle_in: float) -> Prediction:
        return self._rim.predict((speed_in, angle_in))

    def deceleration(self, speed: float) -> Prediction:
        return self._free.predict((speed,))


def describe_models(models: EnvironmentModels) -> dict[str, str]:
    """What the models know, for a log line or ``/diagnostics``: exact, or learned (at which revision of the
    database) and from how many samples of each origin per model."""
    if not isinstance(models, LearnedModels):
        return {'models': type(models).__name__.removesuffix('Models').lower()}
    at = '' if models.revision is None else f' at revision {models.revision}'
    return {'models': f'learned{at}', **{name: ', '.join(f'{origin} {n}' for origin, n in sorted(counts.items()))
                                         for name, counts in models.origins.items()}}


# -- the puck's path ----------------------------------------------------------------------------------------------


_REACH_M = 1e-9
"""How near (m) a path comes to a line to count as reaching it (rounding, when it ends there)."""


def _phi1(k: float, t: float) -> float:
    """(1 - exp(-k t)) / k, t at k = 0: the speed lost per unit of deceleration under ds/dt = -(a0 + k (s - s0))."""
    kt = k * t
    return t * (1.0 - kt / 2 + kt * kt / 6) if abs(kt) < 1e-4 else -math.expm1(-kt) / k


def _phi2(k: float, t: float) -> float:
    """(t - phi1) / k, t^2 / 2 at k = 0: the distance lost likewise."""
    kt = k * t
    return t * t * (0.5 - kt / 6 + kt * kt / 24) if abs(kt) < 1e-4 else (t - _phi1(k, t)) / k


@dataclass(frozen=True, slots=True)
class PathSegment:
    """The puck sliding straight from ``(x, y)`` at ``start_s`` for ``duration_s``, along the unit ``(ux, uy)``.

    Its deceleration is the free-motion model linearised at the start, ``a0 + slope (s - speed)``, so its speed
    and the distance covered have a closed form: exact for a deceleration linear in the speed (the air
    cushion's), and re-linearised each segment otherwise.
    """

    start_s: float
    duration_s: float
    x: float
    y: float
    ux: float
    uy: float
    speed: float
    deceleration: float
    slope: float

    def speed_at(self, tau: float) -> float:
        """The speed ``tau`` s into the segment (0 <= tau <= duration_s)."""
        return max(0.0, self.speed - self.deceleration * _phi1(self.slope, tau))

    def distance_at(self, tau: float) -> float:
        return self.speed * tau - self.deceleration * _phi2(self.slope, tau)

    def state_at(self, tau: float) -> PuckBelief:
        d, s = self.distance_at(tau), self.speed_at(tau)
        return PuckBelief(self.x + self.ux * d, self.y + self.uy * d, self.ux * s, self.uy * s)

    def time_to_speed(self, speed: float) -> float:
        """When the puck has slowed to ``speed`` (inf if the linearised deceleration never gets it there)."""
        lost = self.speed - speed
        if lost <= 0.0:
            return 0.0
        if self.deceleration <= 0.0:
            return math.inf
        if abs(self.slope) < 1e-12:
            return lost / self.deceleration
        ratio = self.slope * lost / self.deceleration
        return -math.log1p(-ratio) / self.slope if ratio < 1.0 else math.inf

    def time_to(self, distance: float, limit: float) -> float | None:
        """When the segment has covered ``distance`` (m), if within ``limit`` s; Newton from below (the distance
        is concave in time while the puck slows, so every step stays short of the root)."""
        if distance <= 0.0:
            return 0.0
        if self.distance_at(limit) < distance - _REACH_M:
            return None
        t = min(distance / self.speed, limit) if self.speed > 0 else limit
        for _ in range(30):
            s = self.speed_at(t)
            miss = distance - self.distance_at(t)
            if abs(miss) < 1e-9 or s <= 0.0:
                break
            t = min(t + miss / s, limit)
        return t


@dataclass(frozen=True, slots=True)
class RimHit:
    """The puck meeting a side rim (``side`` +1 the +y rim, -1 the -y one) at ``(x, y)``, ``time_s`` from now."""

    time_s: float
    x: float
    y: float
    side: int
    speed_in: float
    angle_in: float
    speed_out: float
    angle_out: float
    support: float
    far: bool


@dataclass(frozen=True, slots=True)
class Crossing:
    """The puck's centre reaching the line ``x = x``, ``time_s`` from now, with the rim hits before it; ``support``
    and ``far`` are over every prediction the path used up to there."""

    time_s: float
    x: float
    y: float
    vx: float
    vy: float
    rim_hits: tuple[RimHit, ...]
    support: float
    far: bool


@dataclass(frozen=True, slots=True)
class PuckPath:
    """A predicted path: straight segments between side-rim hits, up to its end.

    ``end`` says why it ends: ``horizon`` (the time asked for), ``stopped`` (the puck comes to rest and stays
    there), ``end_line`` (its centre reaches an end of the table, ``x = +-length/2``; the end rims and the
    goals are not modelled: a puck there is scored or is the next prediction's), ``until_x`` (the line asked
    for). ``support`` is the least support of every prediction used, ``far`` whether any was far.
    """

    segments: tuple[PathSegment, ...]
    rim_hits: tuple[RimHit, ...]
    end: str
    support: float
    far: bool
    supports: tuple[float, ...]
    """Each segment's support: the least of its deceleration's and of the rim hit that began it."""
    fars: tuple[bool, ...]

    @property
    def duration_s(self) -> float:
        last = self.segments[-1]
        return last.start_s + last.duration_s

    def at(self, time_s: float) -> PuckBelief | None:
        """The puck ``time_s`` from now; None past the path's end, unless it stopped (then it rests there)."""
        if time_s < 0.0:
            raise ValueError(f'time {time_s} s is in the past')
        for segment in self.segments:
            if time_s <= segment.start_s + segment.duration_s:
                return segment.state_at(time_s - segment.start_s)
        if self.end == 'stopped':
            rest = self.segments[-1].state_at(self.segments[-1].duration_s)
            return PuckBelief(rest.x, rest.y, 0.0, 0.0)
        return None

    def crossing(self, x_line: float) -> Crossing | None:
        """The first time the centre reaches ``x = x_line`` on this path, or None."""
        support, far = math.inf, False
        for number, segment in enumerate(self.segments):
            support, far = min(support, self.supports[number]), far or self.fars[number]
            end = segment.state_at(segment.duration_s)
            if segment.ux == 0.0 or (x_line - segment.x) * segment.ux < 0.0 or (x_line - end.x) * segment.ux > _REACH_M:
                continue
            tau = segment.time_to((x_line - segment.x) / segment.ux, segment.duration_s)
            if tau is None:
                continue
            at = segment.state_at(tau)
            hits = tuple(h for h in self.rim_hits if h.time_s <= segment.start_s)
            return Crossing(time_s=segment.start_s + tau, x=x_line, y=at.y, vx=at.vx, vy=at.vy, rim_hits=hits,
                            support=support, far=far)
        return None


_MAX_SEGMENTS = 256
_MIN_ANGLE_RAD = 1e-3
"""The least angle a puck leaves a rim at: a model answering zero or less would keep it on the rim for ever."""


def predict_path(models: EnvironmentModels, puck: PuckBelief, *, table: TableGeometry, horizon_s: float,
                 step_s: float = 0.25, stop_speed: float = 0.02, until_x: float | None = None) -> PuckPath:
    """The puck's path for ``horizon_s`` from ``puck``: free motion with the models' deceleration, side rims with
    their rim model (for the centre, the rims are ``puck_radius`` inside the table's width).

    The deceleration is re-linearised at least every ``step_s`` (see :class:`PathSegment`) and after every rim
    hit: a path costs one deceleration query per step and two queries per hit (tens of microseconds each for
    the tabulated learned models, ``benchmarks/environment_models.py``), which a controller pays several
    times a frame. The air cushion's
    drag is viscous, linear in the speed, so a linearisation holds far longer than the default 0.25 s; the
    step is for what curvature learned data show. A puck slower than ``stop_speed`` (m/s) is at rest.
    ``until_x`` ends the path where the centre reaches that line (an aim needs no more of it).
    """
    if not (math.isfinite(horizon_s) and horizon_s > 0 and math.isfinite(step_s) and step_s > 0):
        raise ValueError(f'horizon_s {horizon_s} and step_s {step_s} must be positive')
    if not all(math.isfinite(v) for v in (puck.x, puck.y, puck.vx, puck.vy)):
        raise ValueError(f'puck {puck} is not finite')
    half_width = table.width / 2 - table.puck_radius
    half_length = table.length / 2
    x, y = puck.x, min(max(puck.y, -half_width), half_width)
    speed = puck.speed
    ux, uy = (puck.vx / speed, puck.vy / speed) if speed > 0 else (1.0, 0.0)
    now = 0.0
    segments: list[PathSegment] = []
    hits: list[RimHit] = []
    supports: list[float] = []
    fars: list[bool] = []
    hit_support, hit_far = math.inf, False
    end = 'horizon'
    while len(segments) < _MAX_SEGMENTS:
        if speed <= stop_speed:
            segments.append(PathSegment(now, 0.0, x, y, ux, uy, 0.0, 0.0, 0.0))
            supports.append(hit_support)
            fars.append(hit_far)
            end = 'stopped'
            break
        slowing = models.deceleration(speed)
        segment = PathSegment(now, 0.0, x, y, ux, uy, speed, float(slowing.value[0]), float(slowing.jacobian[0, 0]))
        supports.append(min(hit_support, slowing.support))
        fars.append(hit_far or slowing.far)
        hit_support, hit_far = math.inf, False
        stopping = segment.time_to_speed(stop_speed)
        limit = min(step_s, horizon_s - now, stopping)
        events: list[tuple[float, str]] = []
        if uy != 0.0:
            events.append((((half_width if uy > 0 else -half_width) - y) / uy, 'rim'))
        if ux != 0.0:
            events.append((((half_length if ux > 0 else -half_length) - x) / ux, 'end_line'))
            if until_x is not None and (until_x - x) * ux >= 0.0:
                events.append(((until_x - x) / ux, 'until_x'))
        event, duration = 'step', limit
        for distance, kind in sorted(events):
            at = segment.time_to(distance, limit)
            if at is not None:
                event, duration = kind, at
                break
        segment = PathSegment(now, duration, x, y, ux, uy, segment.speed, segment.deceleration, segment.slope)
        segments.append(segment)
        now += duration
        state = segment.state_at(duration)
        x, y, speed = state.x, state.y, math.hypot(state.vx, state.vy)
        if event in ('end_line', 'until_x'):
            end = event
            break
        if event == 'rim':
            side = 1 if uy > 0 else -1
            y = side * half_width
            angle_in = math.atan2(abs(uy), abs(ux))
            bounce = models.rim(speed, angle_in)
            speed_out = max(0.0, float(bounce.value[0]))
            angle_out = min(max(float(bounce.value[1]), _MIN_ANGLE_RAD), math.pi / 2)
            hits.append(RimHit(now, x, y, side, speed, angle_in, speed_out, angle_out, bounce.support, bounce.far))
            hit_support, hit_far = bounce.support, bounce.far
            ux, uy = math.copysign(math.cos(angle_out), ux), -side * math.sin(angle_out)
            speed = speed_out
        elif now >= horizon_s - 1e-12:
            break
        elif duration == stopping:
            speed = 0.0  # at rest from here: the next turn ends the path there
    return PuckPath(segments=tuple(segments), rim_hits=tuple(hits), end=end, support=min(supports, default=math.inf),
                    far=any(fars), supports=tuple(supports), fars=tuple(fars))


# -- the impact, inverted -----------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ImpactSolution:
    """A paddle velocity (table frame, m/s) at contact with the puck, along the contact ``normal`` (paddle to
    puck), and what the model predicts it sends the puck out at; ``error`` is how far that is from what was
    wanted (m/s), ``support``/``far`` the prediction's."""

    paddle_velocity: tuple[float, float]
    normal: tuple[float, float]
    predicted_out: tuple[float, float]
    error: float
    support: float
    far: bool


def paddle_velocity_for(models: EnvironmentModels, *, puck_velocity: tuple[float, float], wanted_out: tuple[float, float],
                        normal: tuple[float, float] | None = None, iterations: int = 10,
                        tolerance: float = 1e-4) -> ImpactSolution:
    """The paddle velocity at contact that sends a puck arriving at ``puck_velocity`` out at ``wanted_out``.

    With ``normal`` given (where the paddle meets the puck is decided) the unknowns are the paddle's normal
    and tangential speeds, solved by Newton on the impact model's local Jacobian (least squares: a
    frictionless contact cannot change the puck's tangential speed, so what cannot be reached is reported
    as ``error``, not forced). Without it, the normal is solved for too, with the paddle moving along it:
    a frictionless impulse acts along the normal, so it starts at the direction of ``wanted_out -
    puck_velocity`` (the exact answer for a frictionless model, one step for :class:`ExactModels`), and
    Newton corrects it for what the learned model says.
    """
    v = np.array(puck_velocity, dtype=float)
    wanted = np.array(wanted_out, dtype=float)
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(wanted))):
        raise ValueError(f'puck velocity {puck_velocity} and wanted {wanted_out} must be finite')
    fixed = normal is not None
    nx, ny = _unit(*normal, 'the normal') if normal is not None else _unit(*(wanted - v), "the change of the puck's velocity")
    theta = math.atan2(ny, nx)
    # (normal, tangential) paddle speed; the first guess is an elastic impact's, inside the data where a shot was seen
    paddle = np.array([(float(wanted @ (nx, ny)) + float(v @ (nx, ny))) / 2, 0.0])
    prediction, out = None, np.zeros(2)
    for _ in range(max(1, iterations)):
        n = np.array([math.cos(theta), math.sin(theta)])
        t = np.array([-n[1], n[0]])
        vn, vt = float(v @ n), float(v @ t)
        prediction = models.impact(vn, vt, float(paddle[0]), float(paddle[1]))
        fn, ft = float(prediction.value[0]), float(prediction.value[1])
        out = fn * n + ft * t
        miss = wanted - out
        if float(np.hypot(*miss)) < tolerance:
            break
        jac = prediction.jacobian
        if fixed:  # out in the contact frame against the paddle's (normal, tangential) speed
            step = np.linalg.lstsq(jac[:, 2:], np.array([miss @ n, miss @ t]), rcond=1e-6)[0]
            paddle = paddle + step
        else:  # out in the table frame against (theta, the paddle's normal speed); the tangential stays 0
            d_theta = jac[:, 0] * vt - jac[:, 1] * vn  # d(vn_in, vt_in)/d theta = (vt_in, -vn_in)
            column_theta = (d_theta[0] - ft) * n + (d_theta[1] + fn) * t
            column_speed = jac[0, 2] * n + jac[1, 2] * t
            step = np.linalg.lstsq(np.column_stack([column_theta, column_speed]), miss, rcond=1e-6)[0]
            theta += float(step[0])
            paddle[0] += float(step[1])
    assert prediction is not None
    n = np.array([math.cos(theta), math.sin(theta)])
    t = np.array([-n[1], n[0]])
    velocity = paddle[0] * n + paddle[1] * t
    return ImpactSolution(paddle_velocity=(float(velocity[0]), float(velocity[1])), normal=(float(n[0]), float(n[1])),
                          predicted_out=(float(out[0]), float(out[1])), error=float(np.hypot(*(wanted - out))),
                          support=prediction.support, far=prediction.far)


# -- aiming -------------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ShotAim:
    """The puck velocity out of the paddle (m/s) that the models say reaches the target, and the path it takes.

    ``error`` is how far from the target the path crosses the line (m; inf if it never does, or not off the
    rim asked for). ``support``/``far`` are the crossing's.
    """

    velocity: tuple[float, float]
    crossing: Crossing | None
    error: float
    support: float
    far: bool


def aim_shot(models: EnvironmentModels, *, table: TableGeometry, start: tuple[float, float], target: tuple[float, float],
             speed: float, rim: int = 0, horizon_s: float = 3.0, iterations: int = 8, tolerance_m: float = 1e-3) -> ShotAim:
    """The direction to send the puck from ``start`` at ``speed`` so that its centre crosses the line
    ``x = target[0]`` at ``y = target[1]``: straight (``rim`` 0, no rim on the way) or off the side rim ``rim``
    (+1 the +y rim, -1 the -y one, that rim only, once).

    Secant iterations on the direction's angle, each a :func:`predict_path` to the line with the models (the
    rim model turns the puck's direction as well as mirroring it, so the mirror image is only the first guess).
    """
    if rim not in (-1, 0, 1):
        raise ValueError(f'rim {rim} must be -1, 0 or +1')
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f'speed {speed} must be positive')
    half_width = table.width / 2 - table.puck_radius
    dx = target[0] - start[0]
    if rim == 0:
        dy = target[1] - start[1]
    else:
        wall = rim * half_width
        dy = (wall - start[1]) + (wall - target[1])  # through the target's mirror image in the rim
    angle = math.atan2(dy, dx)

    def shoot(a: float) -> tuple[float, Crossing | None]:
        velocity = PuckBelief(start[0], start[1], speed * math.cos(a), speed * math.sin(a))
        path = predict_path(models, velocity, table=table, horizon_s=horizon_s, until_x=target[0])
        crossing = path.crossing(target[0])
        if crossing is None or [h.side for h in crossing.rim_hits] != ([rim] if rim else []):
            return math.inf, crossing
        return crossing.y - target[1], crossing

    miss, crossing = shoot(angle)
    previous: tuple[float, float] | None = None
    for _ in range(iterations):
        if not math.isfinite(miss) or abs(miss) < tolerance_m:
            break
        if previous is not None and previous[1] != miss and previous[0] != angle:
            slope = (miss - previous[1]) / (angle - previous[0])
        else:  # the straight line's (y = y0 + dx tan a), turned over by a bank's mirror
            slope = (1 if rim == 0 else -1) * dx / max(math.cos(angle) ** 2, 1e-6)
        previous = (angle, miss)
        angle -= miss / slope
        miss, crossing = shoot(angle)
    return ShotAim(velocity=(speed * math.cos(angle), speed * math.sin(angle)), crossing=crossing,
                   error=abs(miss) if math.isfinite(miss) else math.inf,
                   support=crossing.support if crossing else 0.0, far=crossing.far if crossing else True)
