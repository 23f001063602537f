"""``python -m drake_adaptive.cli``."""

import sys

from drake_adaptive.cli import main

sys.exit(main())
