"""BARN worlds (Perille et al., "Benchmarking Metric Ground Navigation",
SSRR 2020) as scenarios.

A BARN folder holds ``world_K.world`` (Gazebo SDFormat, read by
:mod:`drake_adaptive.worlds.gazebo`) and ``path_files/path_K.npy`` (the
dataset's reference path as grid cells). Start, goal and the reference
length follow the challenge's own ``run.py`` (``Daffan/the-barn-challenge``).

Choices made here (not fixed by the dataset for this robot):

- **What bounds the world.** Every BARN world carries its own walls: full
  columns of touching cylinders (0.15 m apart, radius 0.075 m) along
  u = -0.075 and u = -4.425 from v = 0.075 to v = 9.525, and a full row
  along v = 0.075 (checked on all 150 even worlds). The fourth side, towards
  the goal, is open: the goal (-2.25, 13) lies 3.5 m beyond the last row.
  So no wall is added: the world is its cylinders, and beyond them the
  plane is free. A robot that leaves through the open side may drive
  round the outside of the field; it cannot get back in but through the
  open side, so this changes nothing for the benchmark but keeps the world
  exactly the dataset's.
- **t_max.** 1500 s, the project's default: at the paper planner's tracking
  speed d_n/Δt = 0.04 m/s that is 60 m of driving, more than 4× the longest
  reference path of the even half (see :func:`reference_path_length`;
  10.1-13.7 m there; the challenge gives its 2 m/s Jackal 100 s, some
  15-20× its T_opt). The stuck rule ends most hopeless runs long
  before it.
- **The robot.** The paper's (body radius 0.2 m) unless ``body_radius`` is
  given; the sonars then move to the new body edge (``mount_radius``), so
  ranges stay clearances. BARN's Jackal is 0.43 × 0.51 m: a disk round it
  has radius 0.335 m.
"""

import os
import typing

import numpy as np

from drake_adaptive.worlds.gazebo import read_world
from drake_adaptive.worlds.scenario import Scenario

START = (-2.25, 3.0, 1.57)
"""The challenge's INIT_POSITION: u, v (m), heading (rad)."""

GOAL = (-2.25, 13.0)
"""INIT_POSITION + GOAL_POSITION (0, 10) of the challenge."""

CELL_RADIUS = 0.075
"""R of the dataset's grid: cylinder radius, half a cell."""

T_MAX = 1500.0
"""Simulated time per run (s); see the module docstring."""

WORKSPACE = [-5.0, -0.5, 0.5, 13.5]
"""Figure bounds: the field with its walls, the start and the goal."""

MAX_PATH_BYTES = 1024 * 1024
"""A reference path file is at most 1 MiB (BARN's are 1-2 KB: some 100
cells of two integers)."""

MAX_CELL = 1000
"""Largest grid index a reference path may hold."""

PathLike = typing.Union[str, os.PathLike]


def world_path(folder: PathLike, index: int) -> str:
    return os.path.join(os.fspath(folder), f"world_{int(index)}.world")


def path_file(folder: PathLike, index: int) -> str:
    return os.path.join(os.fspath(folder), "path_files",
                        f"path_{int(index)}.npy")


def barn_world_name(index) -> str:
    """``barn_<index>``: the name of BARN world ``index`` as a scenario and
    in every benchmark row."""
    return f"barn_{int(index)}"


def load_barn_scenario(folder: PathLike, index: int, *,
                       body_radius: float = None) -> Scenario:
    """The BARN world ``index`` of ``folder`` as a one-start scenario named
    ``barn_<index>``: every cylinder a ``Circle``, start and goal the
    challenge's. Raises ``ValueError`` naming the file on a world it cannot
    read, and ``ScenarioValidationError`` if the robot does not fit (e.g. a
    ``body_radius`` so large that the start overlaps a wall)."""
    from drake_adaptive.worlds.validation import validate_scenario
    path = world_path(folder, index)
    obstacles = read_world(path)
    scenario = Scenario(
        name=barn_world_name(index),
        description=(f"BARN world {int(index)} (Perille et al. 2020, MIT "
                     f"licence), read from {os.path.basename(path)}"),
        goal=list(GOAL), starts=[list(START)], obstacles=obstacles,
        t_max=T_MAX, workspace=list(WORKSPACE))
    if body_radius is not None:
        scenario.robot.body_radius = float(body_radius)
        scenario.sonar.mount_radius = float(body_radius)
    validate_scenario(scenario, source=path)
    return scenario


def reference_points(folder: PathLike, index: int) -> np.ndarray:
    """The reference path in world metres, start -> cells -> goal, as the
    challenge's ``run.py`` builds it: a cell (row, column) is at
    u = row·2R - R - 30·2R, v = column·2R + R + 5."""
    import io
    from drake_adaptive.worlds.files import FileRefused, read_bounded
    path = path_file(folder, index)
    try:
        data = read_bounded(path, MAX_PATH_BYTES, "a reference path file")
        _check_npy_header(data, path)
        cells = np.load(io.BytesIO(data), allow_pickle=False)
    except FileRefused as e:
        raise ValueError(str(e)) from None
    except (OSError, ValueError, EOFError) as e:
        raise ValueError(f"{path}: cannot read the reference path: "
                         f"{' '.join(str(e).split())}") from None
    if not isinstance(cells, np.ndarray) or cells.ndim != 2 or \
            cells.shape[1] != 2 or not len(cells):
        raise ValueError(f"{path}: expected an (n, 2) array of grid cells, "
                         f"got shape {getattr(cells, 'shape', None)}")
    if cells.dtype.kind not in "iuf" or not np.isfinite(cells).all():
        raise ValueError(f"{path}: expected finite numbers (grid cells), "
                         f"got {cells.dtype} with NaN or inf")
    # Compared both ways, not through np.abs: |int64 -2**63| overflows to
    # itself, a negative number that passed the bound.
    if (cells < -MAX_CELL).any() or (cells > MAX_CELL).any():
        raise ValueError(f"{path}: a grid cell beyond ±{MAX_CELL} (BARN's "
                         "grid is 30 × 66 cells)")
    r = CELL_RADIUS
    u = cells[:, 0] * 2.0 * r - r - 30.0 * 2.0 * r
    v = cells[:, 1] * 2.0 * r + r + 5.0
    return np.vstack([START[:2], np.column_stack([u, v]), GOAL])


def _check_npy_header(data: bytes, path) -> None:
    """Refuses (ValueError) a ``.npy`` whose header claims more data than
    the file holds, before numpy allocates it: 128 bytes whose header says
    (4e9, 2) made ``np.load`` ask for 59.6 GiB."""
    import io
    stream = io.BytesIO(data)
    fmt = np.lib.format
    version = fmt.read_magic(stream)
    read = (fmt.read_array_header_1_0 if version == (1, 0)
            else fmt.read_array_header_2_0)
    shape, _, dtype = read(stream)
    if dtype.hasobject:
        return  # np.load refuses it (no pickles)
    count = 1
    for n in shape:
        count *= int(n)
    if count * dtype.itemsize > len(data) - stream.tell():
        raise ValueError(f"its header claims shape {shape} of {dtype}, "
                         f"more than the file's {len(data):,} bytes hold")


def reference_path_length(folder: PathLike, index: int) -> float:
    """Length (m) of the dataset's reference path of world ``index``
    (start -> cells -> goal), against which the challenge measures a run."""
    points = reference_points(folder, index)
    steps = np.diff(points, axis=0)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum())


def available_indices(folder: PathLike) -> list[int]:
    """The indices K of the ``world_K.world`` files in ``folder``."""
    found = []
    for name in os.listdir(os.fspath(folder)):
        stem, ext = os.path.splitext(name)
        if ext == ".world" and stem.startswith("world_") and \
                stem[6:].isdigit():
            found.append(int(stem[6:]))
    return sorted(found)

