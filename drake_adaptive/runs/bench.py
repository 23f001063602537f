"""Timing of the paper suite: wall time per control tick and real-time
factor, as medians over repeats (these machines are shared and noisy)."""

import dataclasses
import statistics

from drake_adaptive.worlds.scenario import Scenario
from drake_adaptive.runs.simulate import simulate


@dataclasses.dataclass
class BenchRow:
    scenario: str
    start_index: int
    outcome: str
    ticks: int
    sim_time: float
    wall_times: list[float]

    @property
    def median_wall_time(self) -> float:
        return statistics.median(self.wall_times)

    @property
    def us_per_tick(self) -> float:
        return 1e6 * self.median_wall_time / max(self.ticks, 1)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.median_wall_time

    def summary(self) -> dict:
        return {"scenario": self.scenario, "start_index": self.start_index,
                "outcome": self.outcome, "ticks": self.ticks,
                "sim_time": round(self.sim_time, 3),
                "median_wall_time": round(self.median_wall_time, 6),
                "us_per_tick": round(self.us_per_tick, 2),
                "real_time_factor": round(self.real_time_factor, 1),
                "repeats": len(self.wall_times)}


def bench_start(scenario: Scenario, start_index: int,
                repeats: int = 3) -> BenchRow:
    """Simulates one start ``repeats`` times; the simulation's own wall time
    (Simulator.AdvanceTo, excluding diagram construction) is recorded."""
    walls = []
    result = None
    for _ in range(repeats):
        result = simulate(scenario, start_index)
        walls.append(result.wall_time)
    return BenchRow(scenario=scenario.name, start_index=start_index,
                    outcome=result.outcome, ticks=result.ticks,
                    sim_time=result.sim_time, wall_times=walls)
