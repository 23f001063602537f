"""Feeds recorded (or made-up) logs to the real Judge in batches, as the
Simulator monitor would, without a Simulator."""

import numpy as np

from drake_adaptive.loop.judge import (
    Judge, JudgeCriteria, JudgedRobot, ObstacleWorld)


class _Log:
    def __init__(self, feed, rows):
        self._feed, self._rows = feed, rows

    def sample_times(self):
        return self._feed.times[:self._feed.count]

    def data(self):
        return self._rows[:, :self._feed.count]


class _Sink:
    def __init__(self, log):
        self._log = log

    def FindLog(self, context):
        return self._log


class Feed:
    """One robot's log, revealed ``count`` samples at a time. ``goal``: one
    [u, v] for every sample, or one per sample; ``criteria`` (default:
    ``radius`` and ``goal_tolerance``) the judge's."""

    def __init__(self, times, poses, modes, goal, *, radius=0.2,
                 goal_tolerance=0.05, name="", period=0.1, criteria=None):
        self.times = np.asarray(times, float)
        self.count = 0
        goals = np.asarray(goal, float)
        if goals.ndim == 1:
            goals = np.tile(goals, (len(self.times), 1))
        self.robot = JudgedRobot(
            name=name, pose_log=_Sink(_Log(self, np.asarray(poses, float).T)),
            mode_log=_Sink(_Log(self, np.asarray(modes, float)[None, :])),
            goal_log=_Sink(_Log(self, goals.T)),
            criteria=criteria or JudgeCriteria(
                body_radius=radius, goal_tolerance=goal_tolerance),
            period=period)


def judge_in_batches(feeds, boundaries, *, obstacles=(), stuck=None,
                     world=None):
    """Runs the real Judge over ``feeds`` (one per robot), revealing the
    samples up to each count in ``boundaries`` (then all of them) and
    checking after each. Returns the Judge."""
    feeds = feeds if isinstance(feeds, (list, tuple)) else [feeds]
    judge = Judge([f.robot for f in feeds],
                  world=world or ObstacleWorld(obstacles), stuck=stuck)
    total = len(feeds[0].times)
    for count in [b for b in boundaries if 0 < b < total] + [total]:
        for f in feeds:
            f.count = count
        if judge.check(None):
            break
    return judge


def batch_schedules(total, decisive):
    """Batch boundaries to try: batches of 50 samples (the monitor's 5 s at
    0.1 s) turning into batches of 1, 2, 3 or 7 for the 300 samples up to
    and past the ``decisive`` one; and batches of 50 that end just before,
    at and just after it."""
    near = max(0, decisive - 300)
    schedules = []
    for step in (1, 2, 3, 7, 50):
        schedules.append(list(range(50, near, 50))
                         + list(range(near, min(total, decisive + 20), step)))
    for k in (decisive - 1, decisive, decisive + 1, decisive + 2):
        schedules.append([k])
        schedules.append(list(range(k % 50, total, 50)))
    return schedules
