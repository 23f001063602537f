"""The paper's scheme carried beyond where its rules fail.

Every step is the paper's :func:`~drake_adaptive.planners.paper.plan_step`,
unchanged, with four reactive additions around it, each behind its own
switch in :class:`~drake_adaptive.params.PlannerParams` (``adaptive_d_s``,
``tangent_leave``, ``reverse_after``, ``hit_memory``) so that its effect is
measured alone, two more that were measured and are off by default
(``goal_side``, ``squeeze_guard``), and a map of where echoes were seen
that steers the reactive rules by a path (``echo_map``,
:mod:`~drake_adaptive.planners._echo_map`).
The measurements that justify each are in the notes beside its code and in
the planners' report (``docs/planners.md``).
"""

import dataclasses
import math

from drake_adaptive.mode import Mode
from drake_adaptive.planners._base import SonarPlanner
from drake_adaptive.planners.paper import (
    LEFT_TURN, RIGHT_TURN, PlannerMemory, area_has_echo, avoidance_heading,
    beyond_object_dropped, clean_ranges, distance_to_object, in_the_way, object_angle, plan_step, step_towards)
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners._echo_map import (
    EchoMap, Plan, carrot, plan_path)
from drake_adaptive.planners._follow import beam_covering
from drake_adaptive.planners.tangent_bug import free_way
from drake_adaptive.systems.beams import (
    body_beam_angles, echo_points, world_beam_angles)

HIT_RADIUS = 0.3
"""Within this (m) of a remembered hit point the robot is back at it."""
HIT_DEPARTED = 1.0
"""A hit point is remembered once the robot has followed the obstacle this
far (m) from it: a short avoidance that ends near where it began is not a
tour of the obstacle, and flipping t_r on it made the robot dither."""
LEAVE_MARGIN = 0.1
"""The TangentBug leave needs d_reach this much (m, = l of eq. 8) below
d_followed."""
LOOK_SPACING = 0.5
"""Distance (m) the robot follows between two looks towards the object."""
BESIDE_DEG = 25.0
"""Sonars at least this far off the heading (s1-s3, s6-s8) measure the
gap beside the robot; the front pair s4, s5 looks at what is ahead."""


@dataclasses.dataclass(frozen=True)
class ExtendedMemory:
    paper: PlannerMemory = dataclasses.field(default_factory=PlannerMemory)
    """The paper's memory, as plan_step keeps it (never mutated once
    stored: plan_step returns a new one)."""
    hits: tuple = ()
    """Remembered hit points (u, v, t_r): toured from at least
    HIT_DEPARTED."""
    hit: tuple = None
    """(u, v) where the present avoidance began; None while tracking."""
    departed: bool = False
    d_followed: float = math.inf
    """TangentBug's d_followed: the least distance to the object of any
    echo point seen on the present boundary."""
    d_hit: float = math.inf
    """d_ro where the present avoidance began."""
    reversed: bool = False
    """Whether the present avoidance has turned back (``reverse_after``)."""
    looking: bool = False
    """Turning in place towards the object to see whether the way is free
    (the TangentBug leave test needs a sonar facing the object)."""
    looked_at: tuple = None
    """(u, v) of the last look: the next one waits until the robot has
    moved ``LOOK_SPACING`` from it."""
    echoes: EchoMap = None
    """``echo_map``: every cell an echo has been seen in (None: off)."""
    plan: Plan = None
    """``echo_map``: the latest path to the object on that map, or None
    when the map leaves none (then the reactive rules alone steer)."""
    plan_age: int = None
    """Steps since ``plan`` was searched (None: never)."""
    followed: int = 0
    """``echo_map``: steps since the present avoidance began."""
    step: int = 0
    """``echo_map``: steps taken (the map's clock)."""


def gap_safety_distance(ranges, params, sonar) -> float:
    """The adaptive safety distance: d_s where the robot has room, else
    half the free width across the robot, never below ``d_s_min``.

    The free width is measured from the echoes of the sonars beside the
    robot (s1-s3 on the left, s6-s8 on the right): their lateral distance
    from the body edge. With an obstacle on both sides, centring the body
    leaves (left + right)/2 on each side; eq. (8) at that d_s holds it
    there. With an obstacle on one side only, d_s as given."""
    left = right = math.inf
    reach = sonar.mount_radius
    beside = math.radians(BESIDE_DEG)
    for angle, r in zip(body_beam_angles(sonar), ranges):
        if r >= sonar.max_range or abs(angle) < beside:
            continue
        y = (reach + r) * math.sin(angle)
        if y > 0.0:
            left = min(left, y - reach)
        else:
            right = min(right, -y - reach)
    if math.isinf(left) or math.isinf(right):
        return params.d_s
    if params.squeeze_guard and min(left, right) < params.d_s_min:
        # Closer than the margin on one side: this is no gap the body
        # passes with d_s_min to spare; the paper's d_s steers off it.
        # Off by default: on BARN 0:300:6 it gave 25/50 reached against
        # 29/50 without (the robot backs out of gaps it used to pass).
        return params.d_s
    return min(params.d_s, max(params.d_s_min, 0.5 * (left + right)))


GOAL_SIDE_TIE_DEG = 45.0
"""Free beams on the two sides whose offsets from the object's direction
differ by less than this are a tie: eq. (7) decides. With 5°
``goal_side`` reached 33/50 (BARN 0:300:6) and 35/50 (2:300:6, one
collision, world 140) but left fig7's three starts stuck (S1 orbits the two
lower squares); with 15° three paper runs looped, with 25° or 35° one; with 45° all 7 paper runs
reach, 32/50 and 31/50 (against 29 and 32 without goal_side): no gain on
the check set, so ``goal_side`` is off by default."""


def goal_side_turn(pose, ranges, goal, sonar):
    """t_r that goes round by the side of the free gap nearest the object.

    A beam without an echo (``ranges`` at d_e) is a free gap; the one whose
    direction is nearest the object's wins, and the robot turns to its
    side (a gap on the left is a left turn, t_r = 0). None when no beam is
    free or the nearest free beams of the two sides tie."""
    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
    best = {LEFT_TURN: math.inf, RIGHT_TURN: math.inf}
    for angle, r in zip(body_beam_angles(sonar), ranges):
        if r < sonar.max_range or angle == 0.0:
            continue
        side = LEFT_TURN if angle > 0.0 else RIGHT_TURN
        best[side] = min(best[side], abs(wrap_angle(angle - bearing)))
    left, right = best[LEFT_TURN], best[RIGHT_TURN]
    if math.isinf(min(left, right)) or abs(left - right) < math.radians(
            GOAL_SIDE_TIE_DEG):
        return None
    return LEFT_TURN if left < right else RIGHT_TURN


REPLAN_STEPS = 10
"""``echo_map``: steps (of dt = 0.1 s) between two path searches on the
map when no new echo lies on the path: 1 s, 0.4 m of travel."""
MAP_MARGIN = 0.0
"""``echo_map``: map cells whose centre lies within the body radius (the
sonars' mount radius: the ports carry no other) plus this (m) of an echo
cell are blocked. The soft band beyond (``_echo_map.SOFT_ZONE``) keeps the
path in the middle of a gap; eq. (8) keeps the body clear. Measured on
BARN (reached of 50, 0:300:6 / 2:300:6, 0 collisions in all): 0 m gave
47 / 48, d_s_min = 0.05 m 46 / 44 (it closed passages of 0.55 m, such as
world 126's, that the adaptive d_s passes); a second search at -CELL when
the first finds none changed nothing (47 / 48). Measured before the
corridor test and the least avoidance; docs/planners.md has every row."""
FORGET_CHOICE = """``forget_after`` (on, 60 s) and ``keep_right`` (off).

**Why forget.** In a crossing two robots that meet side by side each map
the other's trail as a wall, and each tick's new echoes on the other's
body extend that wall as fast as both go: the shortest way round is always
just past the other's front, so each tries to cut in front of the other
and both drive off together (crossings 2r_0, 3r_0, 4r_0, 5r_0 and 6r_1 of
``crossing --robots 2:6 --rotations 3`` stuck so). A map that forgets what
it has not seen again for a while keeps only the trail's last stretch,
and the way round its tail opens. Occupancy maps of changing worlds decay
for the same reason (the "clearing" and decay of ROS costmaps).

**Why 60 s** (2.4 m of the paper's travel): long enough that the walls of
a dead end outlive the robot's way out of it. Measured, reached of 50 BARN
worlds (0:300:6 / 2:300:6, 0 collisions in all), and crossings all arrived
(3 rotations; 5 rotations):

| forget_after | keep_right | BARN | crossings |
|---|---|---|---|
| never | 0 | 45 / 48 | 10/15 |
| never | 0.05 | 46 / 47 | 14/15; 22/25 |
| 30 s | 0.05 | | 15/15 |
| 30 s | 0 | 45 / 46 | |
| 60 s | 0.05 | 45 / 48 | 15/15; 25/25 |
| 120 s | 0.05 | 46 / 48 | 14/15 |
| **60 s** | **0** | **47 / 48** | **15/15; 25/25** |

Random worlds 0-199 with the last row: 200/200; 0-999: 994/1000 (995
never forgetting). **Its cost**: seeds 1000-1999, not tuned on, 988/1000
against 995 (and 1 collision) never forgetting; 8 of the 12 stuck there
(all going round loops) are reached never forgetting (docs/planners.md)."""
MIN_FOLLOW_STEPS = 10
"""``echo_map``: an avoidance lasts at least this many steps (1 s) before
the robot may leave it for the carrot. Without it a robot whose carrot lay
just past the end of the obstacle beside it turned in place, right by
eq. (9) and left towards the carrot, one step each, for ever (4 of 200
random worlds stuck, e.g. seed 124)."""
SIDE_DEADBAND_DEG = 15.0
"""``echo_map``: a carrot within this of the obstacle's direction, or of
the opposite direction, names no side: t_r stays as it is."""


def way_is_clear(pose, ranges, aim, sonar, half_width) -> bool:
    """``echo_map``: whether no echo lies in the corridor of ``half_width``
    (m) from the robot towards ``aim`` (to ``aim`` and half_width beyond).

    A sonar does not tell where in its cone the echo was, so each reading
    counts at the two edges and the centre of its cone's arc.

    **Choice.** This, not the paper's "at the direct front"
    (:func:`in_the_way`: any echo of s3-s6) with the carrot's cone free
    (:func:`tangent_view`), decides when the robot may track the carrot:
    a gap is entered when the body fits the corridor, where the ±45° that
    s3-s6 cover see its edges. BARN, reached of 50 (0:300:6 / 2:300:6,
    0 collisions in both): 49 / 50 with the corridor, 47 / 48 with the
    paper's test (the misses looped at gap mouths, e.g. world 114),
    measured before ``MIN_FOLLOW_STEPS`` (docs/planners.md)."""
    angle = object_angle(pose, aim)
    ux, uy = math.cos(angle), math.sin(angle)
    length = distance_to_object(pose, aim) + half_width
    half = math.radians(sonar.beam_width_deg) / 2.0
    for beam, r in zip(world_beam_angles(pose[2], sonar), ranges):
        if r >= sonar.max_range:
            continue
        reach = sonar.mount_radius + r
        for a in (beam - half, beam, beam + half):
            fx, fy = reach * math.cos(a), reach * math.sin(a)
            along = fx * ux + fy * uy
            if 0.0 < along < length and abs(fx * uy - fy * ux) < half_width:
                return False
    return True


def path_side(pose, ranges, aim, sonar):
    """t_r that goes round the nearest echo by the side of ``aim`` (the
    carrot): LEFT_TURN when it lies counterclockwise of the echo's
    direction (the obstacle then stays on the right). None without an
    echo or within ``SIDE_DEADBAND_DEG`` of ahead of or behind it."""
    near = min(range(len(ranges)), key=lambda i: ranges[i])
    if ranges[near] >= sonar.max_range:
        return None
    x, y = echo_points(pose, ranges, sonar)[near]
    delta = wrap_angle(object_angle(pose, aim)
                       - math.atan2(y - pose[1], x - pose[0]))
    dead = math.radians(SIDE_DEADBAND_DEG)
    if abs(delta) < dead or abs(delta) > math.pi - dead:
        return None
    return LEFT_TURN if delta > 0.0 else RIGHT_TURN


def tangent_view(pose, ranges, goal, params, sonar):
    """(seen, d_reach) of the TangentBug leave test on the eight cones.

    ``seen`` is None when no cone holds the object's direction (the rear,
    or the 20° gaps beside s1/s8); else whether the way there is free: that
    cone without an echo nearer than the object, and its neighbours without
    one nearer than d_s (room for the body beside the free line).
    ``d_reach`` is the distance to the object of the farthest point seen
    free on that line."""
    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
    i = beam_covering(bearing, sonar)
    if i is None:
        return None, math.inf
    free, d_reach = free_way(pose, ranges, goal, sonar)
    for j in (i - 1, i + 1):
        if 0 <= j < len(ranges) and ranges[j] < params.d_s:
            free = False
    return free, d_reach


class ExtendedPlanner(SonarPlanner):
    """The paper's planner with hit-point memory, a TangentBug leave rule
    and a safety distance that adapts to the gap.

    .. pydrake_system::

        name: ExtendedPlanner
        input_ports:
        - pose
        - ranges
        - goal
        output_ports:
        - reference
        - mode

    Ports and update as ``AdaptivePathPlanner``; with every switch off it
    computes exactly what the paper's planner does (tested). Unlike the
    paper's planner it does not restart its memory when the ``goal`` input
    moves (the benchmarks' goals are fixed).

    - ``adaptive_d_s``: each step runs the paper's rules with d_s from
      :func:`gap_safety_distance`. The paper's fixed d_s makes every gap
      narrower than body + 2·d_s a wall.
    - ``tangent_leave``: while following, leave for motion tracking when
      the cone holding the object's direction is free, the way is clear
      (:func:`in_the_way`), and d_reach < d_followed - ``LEAVE_MARGIN``
      (Kamon, Rivlin & Rimon 1998). The paper's situation 1 asks for d_ro
      below its running minimum over the whole run, which a robot that had
      to back away round an obstacle never meets again.
    - ``tangent_leave`` also looks: when the object's direction lies in no
      sonar cone (the ring sees ±105° only) and a free way there could beat
      d_followed, the robot turns in place towards the object until a cone
      holds it, at most once every ``LOOK_SPACING`` of following, and then
      makes the leave test.
    - ``reverse_after``: once per avoidance, when d_ro has grown
      ``reverse_after`` above its value at the hit, t_r flips and the robot
      follows the obstacle back the other way: a bounded search, so that a
      cluster that joins the outer wall is not followed round the world
      (BARN world 0: the paper's planner follows the right wall down and
      round; with this it turns back and reaches the object).
    - ``hit_memory``: a hit point is remembered once the robot has followed
      the obstacle ``HIT_DEPARTED`` from it; arriving within ``HIT_RADIUS``
      of a remembered hit point (following again, or meeting the obstacle
      there again from tracking) flips t_r (Bug-family): the way round
      that side was tried.
    - ``goal_side`` (off by default, measured, see ``GOAL_SIDE_TIE_DEG``):
      at a hit, t_r from :func:`goal_side_turn` instead of eq. (7) when the
      free gaps of the two sides are clearly unequal.
    - ``squeeze_guard`` (off by default, measured, see
      :func:`gap_safety_distance`): with ``adaptive_d_s``, the paper's d_s
      comes back where an echo beside the robot is nearer than d_s_min.
    - ``echo_map``: the echo points seen so far, kept as grid cells in the
      memory, a path to the object on them (unknown is free), and a carrot
      on that path that the rules steer by in place of the object (see
      :meth:`_guided_step`). The reactive rules cannot see that the
      boundary they follow leads away: the eight cones see ±105° and
      nothing of where the robot has been.
    """

    def initial_memory(self):
        return ExtendedMemory()

    def step(self, memory, pose, ranges, goal):
        if not self._params.echo_map:
            return self._reactive_step(memory, pose, ranges, goal,
                                       self._params)
        return self._guided_step(memory, pose, ranges, goal)

    def _step_params(self, ranges, p):
        """``p`` with this step's d_s (``adaptive_d_s``)."""
        if p.adaptive_d_s:
            d_s = gap_safety_distance(ranges, p, self._sonar)
            if d_s != p.d_s:
                return dataclasses.replace(p, d_s=d_s)
        return p

    def _guided_step(self, memory, pose, ranges, goal):
        """``echo_map``: the reactive rules, steered by a path on the map.

        The map takes every echo (also those beyond the object: the map is
        of obstacles, not of this object's way). A path is searched again
        every ``REPLAN_STEPS`` and at once when a new echo cell lies on the
        present one. With no path, the reactive step as the switches say.
        With one, its carrot replaces the object where the reactive rules
        choose a direction, and the TangentBug leave, the turn back and the
        hit memory (which guess at what the map knows) are off:

        - tracking heads for the carrot while the way there is clear
          (:func:`way_is_clear`, the body's corridor) and no echo is
          nearer than d_s_min; else eq. (9) follows the obstacle. Robot
          state selection (r_s) is not used: it compares the obstacle's
          side with the object's direction, which the carrot replaces;
        - at a hit, t_r goes round by the side the path goes
          (:func:`path_side`), and again at every new plan while following;
        - following ends (for tracking the carrot) as soon as that way is
          clear; with the carrot outside every cone the robot first turns
          in place to look (as ``tangent_leave`` does for the object).

        Eq. (8)-(9) with the safety distance (adaptive or not) stay the
        reactive layer that keeps the body clear."""
        p, s = self._params, self._sonar
        ranges = clean_ranges(ranges, s.max_range)
        step = memory.step + 1
        echoes, new = (memory.echoes or EchoMap()).with_echoes(
            pose, ranges, s, step)
        plan = memory.plan
        age = REPLAN_STEPS if memory.plan_age is None else (
            memory.plan_age + 1)
        if age >= REPLAN_STEPS and p.forget_after > 0.0:
            echoes = echoes.forgetting(
                step - round(p.forget_after / p.dt))
        if age >= REPLAN_STEPS or (plan is not None and plan.blocked_by(new)):
            plan, age = plan_path(echoes, pose, goal,
                                  body_radius=s.mount_radius,
                                  margin=MAP_MARGIN,
                                  keep_right=p.keep_right), 0
        memory = dataclasses.replace(memory, echoes=echoes, plan=plan,
                                     plan_age=age, step=step)
        if plan is None:
            return self._reactive_step(memory, pose, ranges, goal, p)
        # Nothing seen yet: the object itself, as the paper tracks it (a
        # carrot on the grid would be off the line by up to half a cell).
        aim = carrot(plan, pose) if len(echoes) else (
            float(goal[0]), float(goal[1]))
        before = memory.paper.mode
        memory, mode, reference = self._reactive_step(
            memory, pose, ranges, goal, dataclasses.replace(
                p, tangent_leave=False, reverse_after=0.0, hit_memory=False,
                goal_side=False))
        if mode == Mode.GOAL_REACHED:
            return memory, mode, reference
        params = self._step_params(ranges, p)
        dropped = beyond_object_dropped(
            ranges, distance_to_object(pose, goal), s.max_range)
        # Tracking the carrot has no eq. (8): it may start only with nothing
        # in the way and no echo nearer than d_s_min beside the robot
        # either. Without the second part the robot, turning towards a
        # carrot, grazed a cylinder at its side (s8 read 0.01 m; BARN 188
        # and 266 with the blocked radius at the body radius).
        clear = way_is_clear(pose, dropped, aim, s, s.mount_radius) and (
            min(dropped) >= p.d_s_min)
        paper = memory.paper

        def track():
            paper.mode = Mode.MOTION_TRACKING
            return (dataclasses.replace(
                memory, paper=paper, hit=None, departed=False, followed=0,
                d_followed=math.inf, looking=False, looked_at=None,
                d_hit=math.inf, reversed=False), Mode.MOTION_TRACKING,
                step_towards(pose, object_angle(pose, aim), params.d_n))

        entering = before == Mode.MOTION_TRACKING
        if clear and (entering or memory.followed >= MIN_FOLLOW_STEPS):
            return track()
        if mode == Mode.MOTION_TRACKING:
            # The paper tracks past an echo beside it (r_s = 1), or leaves
            # by its own rule; the carrot may lie on that side, or the
            # avoidance is too young to end: follow by eq. (9) instead.
            mode = paper.mode = Mode.OBSTACLE_AVOIDANCE
            if entering:
                paper.d_hit = distance_to_object(pose, goal)
            reference = step_towards(pose, avoidance_heading(
                pose[2], dropped, paper.t_r, params=params, sonar=s),
                params.d_n)
        memory = dataclasses.replace(
            memory, followed=0 if entering else memory.followed + 1)
        looking, looked_at = memory.looking, memory.looked_at
        if not entering:
            # The carrot outside every cone (behind, as often when the
            # path turns back): turn in place until a cone holds it, then
            # the leave test above; at most once per LOOK_SPACING of
            # following. A disc turning in place sweeps nothing.
            bearing = wrap_angle(object_angle(pose, aim) - pose[2])
            here = (float(pose[0]), float(pose[1]))
            if beam_covering(bearing, s) is None:
                if looking or looked_at is None or math.hypot(
                        here[0] - looked_at[0],
                        here[1] - looked_at[1]) > LOOK_SPACING:
                    return (dataclasses.replace(
                        memory, paper=paper, looking=True, looked_at=here),
                        Mode.SELF_ROTATION_CCW if bearing > 0.0
                        else Mode.SELF_ROTATION_CW, here)
            elif looking:
                looking, looked_at = False, here
        memory = dataclasses.replace(memory, looking=looking,
                                     looked_at=looked_at)
        if mode == Mode.OBSTACLE_AVOIDANCE and (entering or age == 0):
            side = path_side(pose, dropped, aim, s)
            if side is not None and side != paper.t_r:
                paper.t_r = side
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, side, params=params, sonar=s),
                    params.d_n)
        return dataclasses.replace(memory, paper=paper), mode, reference

    def _reactive_step(self, memory, pose, ranges, goal, p):
        """The paper's step with the reactive additions that ``p`` turns
        on."""
        s = self._sonar
        ranges = clean_ranges(ranges, s.max_range)
        params = self._step_params(ranges, p)
        prev = memory.paper
        paper, reference = plan_step(prev, pose, ranges, goal,
                                     params=params, sonar=s)
        mode = paper.mode
        here = (float(pose[0]), float(pose[1]))
        if p.goal_side and prev.mode == Mode.MOTION_TRACKING and (
                mode == Mode.OBSTACLE_AVOIDANCE):
            dropped = beyond_object_dropped(
                ranges, distance_to_object(pose, goal), s.max_range)
            t_r = goal_side_turn(pose, dropped, goal, s)
            if t_r is not None and t_r != paper.t_r and area_has_echo(
                    dropped, t_r, s.max_range):
                paper.t_r = t_r
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, t_r, params=params, sonar=s),
                    params.d_n)
        if mode in (Mode.MOTION_TRACKING, Mode.GOAL_REACHED):
            return (dataclasses.replace(
                memory, paper=paper, hit=None, departed=False,
                d_followed=math.inf, looking=False, looked_at=None,
                d_hit=math.inf, reversed=False), mode, reference)
        d_ro = distance_to_object(pose, goal)
        dropped = beyond_object_dropped(ranges, d_ro, s.max_range)
        hits, hit, departed = memory.hits, memory.hit, memory.departed
        if p.hit_memory:
            entering = prev.mode == Mode.MOTION_TRACKING
            if entering:
                hit, departed = here, False
            flip = None
            for k, (u, v, t_r) in enumerate(hits):
                if math.hypot(here[0] - u, here[1] - v) < HIT_RADIUS and (
                        entering or departed):
                    flip = k
                    break
            if flip is not None:
                u, v, t_r = hits[flip]
                paper.t_r = 1 - t_r
                hits = hits[:flip] + ((u, v, paper.t_r),) + hits[flip + 1:]
                hit, departed = here, False
                if mode == Mode.OBSTACLE_AVOIDANCE:
                    reference = step_towards(pose, avoidance_heading(
                        pose[2], dropped, paper.t_r, params=params, sonar=s),
                        params.d_n)
            elif hit is not None and not departed and math.hypot(
                    here[0] - hit[0], here[1] - hit[1]) > HIT_DEPARTED:
                departed = True
                hits = hits + ((hit[0], hit[1], paper.t_r),)
        d_hit, turned_back = memory.d_hit, memory.reversed
        if prev.mode == Mode.MOTION_TRACKING:
            d_hit, turned_back = d_ro, False
        if p.reverse_after > 0.0 and not turned_back and (
                d_ro > d_hit + p.reverse_after):
            # Bounded search along the boundary: the way round this side
            # leads away from the object; try the other side, once.
            turned_back = True
            paper.t_r = 1 - paper.t_r
            hit, departed = None, False
            if mode == Mode.OBSTACLE_AVOIDANCE:
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, paper.t_r, params=params, sonar=s),
                    params.d_n)
        memory = dataclasses.replace(memory, d_hit=d_hit,
                                     reversed=turned_back)
        d_followed = memory.d_followed
        looking, looked_at = memory.looking, memory.looked_at
        if p.tangent_leave:
            for (x, y), r in zip(echo_points(pose, dropped, s), dropped):
                if r < s.max_range:
                    d_followed = min(d_followed,
                                     math.hypot(x - goal[0], y - goal[1]))
            seen, d_reach = tangent_view(pose, dropped, goal, params, s)
            if seen is None:
                # The object's direction is outside every cone. Worth a
                # look only if a free way there could beat d_followed.
                promising = (d_ro - s.mount_radius - s.max_range
                             < d_followed - LEAVE_MARGIN)
                if looking or (promising and (looked_at is None or math.hypot(
                        here[0] - looked_at[0], here[1] - looked_at[1])
                        > LOOK_SPACING)):
                    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
                    turn = (Mode.SELF_ROTATION_CCW if bearing > 0.0
                            else Mode.SELF_ROTATION_CW)
                    return (dataclasses.replace(
                        memory, hits=hits, hit=hit, departed=departed,
                        d_followed=d_followed, looking=True,
                        looked_at=here), turn, here)
            else:
                if looking:
                    looking, looked_at = False, here
                # The way must also be clear as the paper's own leave asks
                # (no echo of s3..s6): without it, 18 of 50 BARN worlds
                # (every 6th even one) ended in a collision just after a
                # leave, against none with it.
                if seen and d_reach < d_followed - LEAVE_MARGIN and not (
                        in_the_way(dropped, params=params, sonar=s)):
                    paper.mode = Mode.MOTION_TRACKING
                    return (dataclasses.replace(
                        memory, paper=paper, hits=hits, hit=None,
                        departed=False, d_followed=math.inf, looking=False,
                        looked_at=None, d_hit=math.inf, reversed=False),
                        Mode.MOTION_TRACKING,
                        step_towards(pose, object_angle(pose, goal),
                                     params.d_n))
        return (dataclasses.replace(
            memory, paper=paper, hits=hits, hit=hit, departed=departed,
            d_followed=d_followed, looking=looking, looked_at=looked_at),
            mode, reference)
