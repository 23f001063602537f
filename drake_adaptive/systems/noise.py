"""Sensor and odometry noise, as systems placed between the true signals and
the planner. All off by default; seeded, so a noisy run replays exactly.

The noise at a tick is drawn from a generator seeded by (seed, stream,
tick index), not from a generator carried along: each system's output is
then a function of its context alone (time, input, state), as Drake expects,
and a run replays whatever else is evaluated in between.
"""

import dataclasses
import math

import numpy as np
import typing
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import LeafSystem

from drake_adaptive.params import (
    NON_NEGATIVE, POSITIVE, Range, _Checked, checked_params, number_problem,
    raise_problems)
from drake_adaptive.systems import _twins
from drake_adaptive.systems._parameters import Tunable

_RANGE_STREAM, _ODOMETRY_STREAM = 1, 2


@dataclasses.dataclass
class NoiseParams(_Checked):
    """Noise on what the planner sees; every field 0 means no noise."""

    GROUP: typing.ClassVar[str] = "noise"
    RANGES: typing.ClassVar[dict] = {
        "range_sigma": NON_NEGATIVE,
        "miss_probability": Range(low=0.0, high=1.0, closed_low=True),
        "drift_distance": NON_NEGATIVE, "drift_heading": NON_NEGATIVE,
        "seed": Range(low=0, closed_low=True, high=2**32 - 1)}

    range_sigma: float = 0.0
    """Standard deviation (m) of Gaussian noise added to each echo (a
    reading below d_e); the noisy reading is clipped to [0, d_e]."""

    miss_probability: float = 0.0
    """Chance that a reading reports no echo (d_e) whatever is there."""

    drift_distance: float = 0.0
    """Standard deviation of the relative error of each odometry step's
    translation (0.02: 2 % per step, uncorrelated between steps)."""

    drift_heading: float = 0.0
    """Heading random walk of the odometry (rad per √m of wheel travel):
    after wheel travel s the heading error has standard deviation
    drift_heading · √s. Heading error is what makes odometry drift."""

    seed: int = 0
    """Seed of every noise stream of the run."""

    @property
    def ranges_enabled(self) -> bool:
        return self.range_sigma > 0.0 or self.miss_probability > 0.0

    @property
    def odometry_enabled(self) -> bool:
        return self.drift_distance > 0.0 or self.drift_heading > 0.0

    @property
    def enabled(self) -> bool:
        return self.ranges_enabled or self.odometry_enabled


def _checked(noise: NoiseParams, what: str, **positive) -> NoiseParams:
    """A copy of ``noise`` after checking it and the positive numbers
    ``positive`` (``ValueError`` naming each bad field)."""
    noise = checked_params(what, "noise", noise, NoiseParams)
    problems = noise.problems()
    for name, value in positive.items():
        message = number_problem(value, POSITIVE)
        if message:
            problems.append((name, message))
    raise_problems(problems, what)
    return noise


def _generator(seed: int, stream: int, tick: int) -> np.random.Generator:
    return np.random.default_rng((int(seed), stream, int(tick)))


def _tick(time: float, period: float) -> int:
    return int(math.floor(time / period + 1e-6))


@dataclasses.dataclass
class RangeNoiseTunables:
    """:class:`NoisyRanges`' abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`)."""

    noise: NoiseParams
    max_range: float


@dataclasses.dataclass
class OdometryTunables:
    """:class:`OdometryDrift`'s abstract parameter."""

    noise: NoiseParams
    half_axle: float


class NoisyRanges(LeafSystem, Tunable):
    """Gaussian range noise and missed echoes on a sonar ring's readings.

    .. pydrake_system::

        name: NoisyRanges
        input_ports:
        - ranges
        output_ports:
        - ranges

    - ``ranges`` (input) [d_s1 .. d_sn] (m): the true readings, in
      [0, d_e], d_e meaning no echo.
    - ``ranges`` (output): the same with, per reading, probability
      ``miss_probability`` of reading d_e (a lost echo) and otherwise, for
      an echo, Gaussian noise of ``range_sigma`` clipped to [0, d_e]. A
      reading of d_e stays d_e: noise does not invent echoes.

    The output is computed from the input (direct feedthrough, no delay);
    the noise is the same over each ``period`` and new in the next.
    ``noise`` and ``max_range`` are the defaults of its abstract parameter
    (a :class:`RangeNoiseTunables`).
    """

    def __init__(self, *, noise: NoiseParams, max_range: float,
                 count: int = 8, period: float = 0.1):
        # Converts to the float-valued twin of systems/_twins.py.
        super().__init__(_twins.twin_converter(
            _twins.vector_twin, scalars=(AutoDiffXd,)))
        self._noise = _checked(noise, "NoisyRanges", max_range=max_range,
                               period=period)
        self._max_range = float(max_range)
        self._period = float(period)
        self._count = count
        self._declare_tunables(RangeNoiseTunables(
            noise=self._noise, max_range=self._max_range), self._rebuilt)
        self._input = self.DeclareVectorInputPort("ranges", count)
        self._output = self.DeclareVectorOutputPort(
            "ranges", count, self._calc)

    def get_input_port(self):
        return self._input

    def get_output_port(self):
        return self._output

    def _rebuilt(self, tunables: RangeNoiseTunables):
        return NoisyRanges(noise=tunables.noise,
                           max_range=tunables.max_range, count=self._count,
                           period=self._period)

    def _calc(self, context, output):
        rules = self._twin(context)
        noise, max_range = rules._noise, rules._max_range
        ranges = np.array(self._input.Eval(context), dtype=float)
        rng = _generator(noise.seed, _RANGE_STREAM,
                         _tick(context.get_time(), self._period))
        gaussian = rng.standard_normal(len(ranges))
        missed = rng.random(len(ranges)) < noise.miss_probability
        echo = ranges < max_range
        noisy = np.where(echo, ranges + noise.range_sigma * gaussian,
                         ranges)
        noisy = np.clip(noisy, 0.0, max_range)
        noisy[missed] = max_range
        output.SetFromVector(noisy)


def compose(pose, step):
    """``pose`` moved by ``step`` = (forward, left, turn) in its own frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return (pose[0] + c * step[0] - s * step[1],
            pose[1] + s * step[0] + c * step[1], pose[2] + step[2])


def relative_step(start, end):
    """The (forward, left, turn) that takes pose ``start`` to ``end``."""
    c, s = math.cos(start[2]), math.sin(start[2])
    du, dv = end[0] - start[0], end[1] - start[1]
    return (c * du + s * dv, -s * du + c * dv, end[2] - start[2])


class OdometryDrift(LeafSystem, Tunable):
    """Dead-reckoned pose that drifts from the true one.

    .. pydrake_system::

        name: OdometryDrift
        input_ports:
        - pose
        output_ports:
        - pose

    - ``pose`` (input) [u, v, θ]: the true pose.
    - ``pose`` (output) [u, v, θ]: the odometry's estimate. It starts at the
      true pose and integrates the true motion of each ``period`` with that
      step's translation scaled by 1 + ``drift_distance`` · N(0, 1) and its
      heading change offset by ``drift_heading`` · √(wheel travel) · N(0, 1)
      (wheel travel: |translation| + half_axle · |turn|).

    The state holds the estimate and the true pose at the last update; the
    output adds the true motion since then (noise-free until the next
    update), so the estimate has no delay on the true pose. ``noise`` and
    ``half_axle`` are the defaults of its abstract parameter (an
    :class:`OdometryTunables`).
    """

    def __init__(self, *, noise: NoiseParams, half_axle: float = 0.167,
                 period: float = 0.1):
        # Converts to the float-valued twin of systems/_twins.py.
        super().__init__(_twins.twin_converter(
            _twins.vector_twin, scalars=(AutoDiffXd,)))
        self._noise = _checked(noise, "OdometryDrift", half_axle=half_axle,
                               period=period)
        self._half_axle = float(half_axle)
        self._period = float(period)
        self._declare_tunables(OdometryTunables(
            noise=self._noise, half_axle=self._half_axle), self._rebuilt)
        self._input = self.DeclareVectorInputPort("pose", 3)
        # [estimate (3), true pose at the last update (3)].
        self._state = self.DeclareDiscreteState(6)
        self._output = self.DeclareVectorOutputPort(
            "pose", 3, self._calc)
        self.DeclareInitializationDiscreteUpdateEvent(update=self._start)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._step)

    def get_input_port(self):
        return self._input

    def get_output_port(self):
        return self._output

    def _rebuilt(self, tunables: OdometryTunables):
        return OdometryDrift(noise=tunables.noise,
                             half_axle=tunables.half_axle,
                             period=self._period)

    def _start(self, context, discrete_state):
        pose = self._input.Eval(context).tolist()
        discrete_state.set_value(self._state, pose + pose)

    def _parts(self, context):
        state = context.get_discrete_state(self._state).get_value().tolist()
        return state[:3], state[3:], self._input.Eval(context).tolist()

    def _calc(self, context, output):
        estimate, last, now = self._parts(context)
        output.SetFromVector(compose(estimate, relative_step(last, now)))

    def _step(self, context, discrete_state):
        estimate, last, now = self._parts(context)
        forward, left, turn = relative_step(last, now)
        rules = self._twin(context)
        rng = _generator(rules._noise.seed, _ODOMETRY_STREAM,
                         _tick(context.get_time(), self._period))
        n_distance, n_heading = rng.standard_normal(2)
        scale = 1.0 + rules._noise.drift_distance * n_distance
        travel = math.hypot(forward, left) + rules._half_axle * abs(turn)
        turn += rules._noise.drift_heading * math.sqrt(travel) * n_heading
        estimate = compose(estimate, (forward * scale, left * scale, turn))
        discrete_state.set_value(self._state, list(estimate) + now)
