"""``python -m mrgear.analysis.cli``: the `mrgear` command."""

import sys

from .main import main

sys.exit(main())
