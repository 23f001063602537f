"""The compiled kernels load when numba has nowhere to write its cache (a
system install run by a service account): no cache, not an import error."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

import drake_adaptive

PACKAGE = pathlib.Path(drake_adaptive.__file__).parent

SCRIPT = """
import drake_adaptive
from drake_adaptive import Box, SonarRing
from drake_adaptive.systems import _kernels
ring = SonarRing(obstacles=[Box(center=[0.8, 0.0], size=[0.2, 10.0])])
print(type(_kernels.cast_body_rays._cache).__name__,
      round(float(ring.measure((0.0, 0.0, 0.0))[3]), 4))
"""


def _lock(folder: pathlib.Path) -> bool:
    """Makes ``folder`` and every folder below unwritable (root ignores
    modes, so there the immutable attribute); True when that holds."""
    folders = [folder, *(p for p in folder.rglob("*") if p.is_dir())]
    if os.geteuid() == 0:
        if shutil.which("chattr") is None:
            return False
        subprocess.run(["chattr", "+i", *map(str, folders)],
                       capture_output=True)
    else:
        for f in folders:
            f.chmod(0o555)
    try:
        (folder / "probe").touch()
    except OSError:
        return True
    (folder / "probe").unlink()
    return False


def _unlock(folder: pathlib.Path) -> None:
    folders = [folder, *(p for p in folder.rglob("*") if p.is_dir())]
    if os.geteuid() == 0:
        subprocess.run(["chattr", "-i", *map(str, folders)],
                       capture_output=True)
    else:
        for f in folders:
            f.chmod(0o755)


def test_import_without_a_writable_cache(tmp_path):
    site = tmp_path / "site"
    shutil.copytree(PACKAGE, site / "drake_adaptive",
                    ignore=shutil.ignore_patterns("__pycache__"))
    home = tmp_path / "home"
    home.mkdir()
    try:
        if not (_lock(site) and _lock(home)):
            pytest.skip("cannot make a folder unwritable here")
        env = {k: v for k, v in os.environ.items()
               if not k.startswith("NUMBA_")}
        env.update(HOME=str(home), PYTHONPATH=str(site),
                   PYTHONDONTWRITEBYTECODE="1", XDG_CACHE_HOME=str(home))
        run = subprocess.run([sys.executable, "-c", SCRIPT], cwd=home,
                             env=env, capture_output=True, text=True,
                             timeout=300)
    finally:
        _unlock(site)
        _unlock(home)
    assert run.returncode == 0, run.stderr[-2000:]
    # Compiled without a cache (the condition really was hit), and reading
    # what this process's (cached) kernels read.
    ring = drake_adaptive.SonarRing(
        obstacles=[drake_adaptive.Box(center=[0.8, 0.0], size=[0.2, 10.0])])
    expected = str(round(float(ring.measure((0.0, 0.0, 0.0))[3]), 4))
    assert run.stdout.split() == ["NullCache", expected]
