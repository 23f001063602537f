"""suite.py with rule n (wedge_beams.py) patched in."""
import os
import runpy
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import wedge_beams  # noqa: E402,F401

runpy.run_path(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                            "suite.py"), run_name="__main__")
