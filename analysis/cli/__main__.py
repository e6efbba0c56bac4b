"""``python -m mrgear.analysis.cli``: the `mrgear` command."""

from .main import run

run()
