"""The crossing benchmark: N robots on a circle, each driving to its
antipode, sensing one another through SceneGraph.

Every robot is the paper's (or the chosen planner's) closed loop added with
:func:`~drake_adaptive.loop.robots.add_adaptive_robot` and a shared
``scene_graph``: its :class:`SceneGraphSonarRing` senses every other
robot's body, nothing else (the world is empty). A crossing is judged by
the multi-robot judge (``simulate_robots``): two bodies that overlap are a
``collision`` (contact) for each robot still undecided.

Choices (where the crossing benchmark's brief is silent):

- Circle radius 2 m: neighbours of six robots then start 2 m apart (five
  body diameters), and every robot's straight way (4 m) passes the centre
  where they all meet.
- Rotations: crossing ``k`` of ``K`` turns the whole ring by
  k · (2π/N) / K, so that the K crossings of N robots are not the same
  world turned by a symmetry of the ring (and the robots meet the paper's
  sonar gaps at different angles). Robots start facing the centre.
- t_max 600 s: the straight way at the paper's 0.04 m/s takes 100 s.
- Reference length: the straight 2R less the judge's goal tolerance.
"""

import dataclasses
import math
import time
import typing

from drake_adaptive.loop.rows import RunRow

RADIUS = 2.0
T_MAX = 600.0


@dataclasses.dataclass
class Crossing:
    """One crossing: ``robots`` robots, rotation ``rotation`` of
    ``rotations``."""

    robots: int
    rotation: int = 0
    rotations: int = 1
    radius: float = RADIUS

    @property
    def name(self) -> str:
        return f"crossing_{self.robots}r_{self.rotation}of{self.rotations}"

    # A crossing is a batch task's world (engine/tasks.py): its name, its
    # one "start" (every robot starts on the ring), and its key.
    start = 0

    @property
    def world_id(self) -> str:
        return self.name

    def key(self) -> str:
        return (f"crossing:{self.robots}:{self.rotation}:{self.rotations}:"
                f"{self.radius!r}")

    def starts_and_goals(self) -> list[tuple[list[float], list[float]]]:
        """(start [u, v, θ], goal [u, v]) of each robot."""
        if self.robots < 1 or not 0 <= self.rotation < self.rotations:
            raise ValueError(f"{self.name}: need at least one robot and "
                             "0 <= rotation < rotations")
        offset = self.rotation * (2.0 * math.pi / self.robots) / \
            self.rotations
        out = []
        for k in range(self.robots):
            angle = offset + 2.0 * math.pi * k / self.robots
            u, v = self.radius * math.cos(angle), self.radius * math.sin(
                angle)
            heading = math.atan2(-v, -u)
            out.append(([u, v, heading], [-u, -v]))
        return out


def crossings(robot_counts: typing.Iterable[int], rotations: int
              ) -> list[Crossing]:
    """Every crossing of the benchmark: each count, each rotation."""
    return [Crossing(robots=n, rotation=k, rotations=rotations)
            for n in robot_counts for k in range(rotations)]


def build_crossing(crossing: Crossing, *, planner: str = "paper",
                   scenario=None):
    """The diagram of ``crossing`` (robots named ``r0``, ``r1``, …, robot
    and planner parameters from ``scenario``, default the paper's).
    Returns (diagram, robots)."""
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive.loop.robots import add_adaptive_robot
    from drake_adaptive.worlds.multibody import add_scenario_world
    from drake_adaptive.worlds.scenario import Scenario
    scenario = scenario or Scenario()
    builder = DiagramBuilder()
    _, scene_graph = add_scenario_world(builder, Scenario())
    robots = []
    palette = [(0.2, 0.4, 0.8, 1.0), (0.8, 0.3, 0.2, 1.0),
               (0.2, 0.6, 0.3, 1.0), (0.6, 0.3, 0.7, 1.0),
               (0.9, 0.6, 0.1, 1.0), (0.3, 0.7, 0.8, 1.0)]
    for k, (start, goal) in enumerate(crossing.starts_and_goals()):
        robots.append(add_adaptive_robot(
            builder, name=f"r{k}", start=start, goal=goal,
            scene_graph=scene_graph, robot=scenario.robot,
            sonar=scenario.sonar, planner=scenario.planner,
            controller=scenario.controller,
            color=palette[k % len(palette)], kind=planner, log=True))
    diagram = builder.Build()
    diagram.set_name(crossing.name)
    return diagram, robots


def run_crossing(robots: int, rotation: int, rotations: int,
                 planner: str = "paper") -> list[RunRow]:
    """Simulates one crossing; one row per robot (``world`` the crossing's
    name and the robot's). Never raises: a crossing that does is one
    ``error`` row per robot."""
    from drake_adaptive.benchmarks.summary import error_run, from_result
    from drake_adaptive.benchmarks.suites import suite_criteria
    crossing = Crossing(robots=robots, rotation=rotation,
                        rotations=rotations)
    began = time.perf_counter()
    try:
        from drake_adaptive.loop.simulate import simulate_robots
        from drake_adaptive.worlds.scenario import Scenario
        scenario = Scenario()
        diagram, added = build_crossing(crossing, planner=planner,
                                        scenario=scenario)
        criteria = suite_criteria(scenario)
        results = simulate_robots(diagram, added, t_max=T_MAX,
                                  criteria=criteria)
        reference = 2.0 * crossing.radius - criteria.goal_tolerance
        return [from_result(result, suite="crossing",
                            world=f"{crossing.name}/{robot.name}",
                            planner=planner, v_max=scenario.robot.v_max,
                            reference_length=reference, began=began,
                            reachable=True, certain=True)
                for robot, result in zip(added, results)]
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- error rows
        return [error_run("crossing", f"{crossing.name}/r{k}", planner, e,
                          began) for k in range(robots)]


def crossing_summary(rows: typing.Sequence[RunRow]) -> dict:
    """Per crossing: all robots arrived? any contact? Counted over the
    crossings in ``rows``."""
    by_crossing = {}
    for row in rows:
        by_crossing.setdefault(row.world.split("/")[0], []).append(row)
    all_arrived = sum(all(r.outcome == "reached" for r in group)
                      for group in by_crossing.values())
    contacts = sum(any(r.outcome == "collision" for r in group)
                   for group in by_crossing.values())
    return {"crossings": len(by_crossing), "all_arrived": all_arrived,
            "with_contact": contacts,
            "robots": len(rows),
            "robots_arrived": sum(r.outcome == "reached" for r in rows)}
