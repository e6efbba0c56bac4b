"""The `mrgear` command line, one module per command group.

* :mod:`.main`: the parser (:func:`build_parser` registers the groups of
  :data:`~.main.GROUPS`), one-line errors, exit codes and signal handling
  (:func:`main`; :func:`run`, the console script, tunes the process for one command);
* :mod:`.options`: the option types and the model options every group shares,
  and loading the model they name through :func:`mrgear.load_model`;
* the groups: :mod:`.model` (derive, modal, hysteresis), :mod:`.ride`
  (simulate, compare, tune, freq, sweep), :mod:`.touchdown` (droptest,
  touchdown, validate), :mod:`.export` (fmu), :mod:`.bench` (bench),
  :mod:`.paper` (report, reproduce).

A command parses its options, calls :mod:`mrgear.api` and prints what it wrote.
"""

from .main import GROUPS, OneLineParser, build_parser, main, run

__all__ = ["GROUPS", "OneLineParser", "build_parser", "main", "run"]
