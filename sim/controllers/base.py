"""What every voltage law is: a sampled-data controller the compiled core runs, and its registry entry.

A controller reads the measurements of every MR element (the force elements that
take a voltage) every ``1/sample_rate`` seconds and holds the commanded voltage in
between; the voltage is clipped to ``[0, v_limit]``.  The default rate, 1 kHz, is
about 50 times the highest natural frequency of the paper's aircraft (21 Hz) and 30
times the MR voltage filter's corner (eta = 190 1/s, 30 Hz), so the hold adds less
than 1 degree of phase at the modes that matter; it is also the rate at which
results are recorded.

Each law is one module of this package: its :class:`Controller` subclass, its
compiled ``command`` (called by :mod:`sim.controllers.dispatch`) and its
:class:`LawSpec` (kind code, gains-file schema, parameter-vector length, how it
is built from a gains file, what the model must have, help text).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..core.integrator import LEAF
from ..errors import MrgearError
from ..mr_damper import VOLTAGE_MAX
from .schema import LawGains, LawSchema

#: How each law's sample (its ``command``, called by sim.controllers.dispatch.control) and its helpers are
#: compiled: like the kernels' step functions (sim.core.integrator.LEAF: strict arithmetic, no GIL, no
#: reference counting, for a sample allocates nothing), and on their own and cached, so that one compile
#: serves every model (inlined into ``control`` the nine laws took 8 s of every new kernel's compilation).
SAMPLE_OPTIONS = {**LEAF, "cache": True}

DEFAULT_SAMPLE_RATE = 1000.0  # Hz
DEFAULT_V_LIMIT = VOLTAGE_MAX  # V
#: Force element kinds a voltage law drives (the others, tires and oleo struts, take no voltage).
CONTROLLED_KINDS = ("mr_damper", "mr_strut")

# Rows of the measurement array every law reads (sim.controllers.dispatch), one column per MR element.
M_TOP = 0          # top point's displacement from its reference (static equilibrium or touchdown), m
M_TOP_VEL = 1      # top point's velocity, m/s
M_STROKE = 2       # stroke, m (extension positive)
M_STROKE_RATE = 3  # m/s
M_VALVE = 4        # the MR valve's force, N (the part a voltage changes)
M_FORCE = 5        # the element's whole force F, N (+F on the bottom, -F on the top)
M_STROKE_MAX = 6   # its stroke limit, m (struts; 0 for an mr_damper)
MEASUREMENTS = ("top", "top_vel", "stroke", "stroke_rate", "valve", "force", "stroke_max")


class ControllerError(MrgearError, ValueError):
    pass


def controlled_forces(model) -> tuple[str, ...]:
    """The force elements of ``model`` (a NumericModel, or anything with forces and force_kinds) that take a voltage."""
    return tuple(f for f, k in zip(model.forces, model.force_kinds) if k in CONTROLLED_KINDS)


@dataclass(frozen=True)
class Controller:
    """Base class; subclasses give the kernel kind, parameters and table."""

    sample_rate: float = DEFAULT_SAMPLE_RATE
    v_limit: float = DEFAULT_V_LIMIT
    #: (path, sha256 of its bytes, the table the law was built from or None: its defaults) of the gains file the
    #: law was built with; () if none
    gains_file: tuple = field(default=(), kw_only=True, compare=False)

    name = "controller"

    def provenance(self) -> dict:
        """Where the law's gains came from, for result metadata: the gains file, its content hash and the table
        used (None: the file has none for this law, which runs on its defaults); {} without a file."""
        if not self.gains_file:
            return {}
        path, sha256, table = self.gains_file
        return {"gains_file": path, "gains_sha256": sha256, "gains_table": table}

    def kernel_kind(self) -> int:
        raise NotImplementedError

    def kernel_params(self, n_mr: int) -> np.ndarray:
        """The law's parameter vector for a model with ``n_mr`` MR elements (layout: the law's module)."""
        raise NotImplementedError

    def kernel_table(self) -> np.ndarray:
        return np.zeros((2, 2))

    def steps_per_sample(self, dt: float) -> int:
        """Kernel steps per controller sample; the period must be a whole number of steps."""
        if not self.sample_rate > 0:
            raise ControllerError(f"{self.name}: sample_rate = {self.sample_rate}: must be positive")
        ratio = 1.0 / (self.sample_rate * dt)
        steps = int(round(ratio))
        if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
            raise ControllerError(
                f"{self.name}: sample period 1/{self.sample_rate:g} Hz is not a whole number of steps dt = {dt:g} s")
        return steps

    def settings(self, forces: tuple[str, ...]) -> dict:
        """Every parameter of the law as used, for provenance (``mrgear.json``, ``metrics.json``)."""
        p = self.kernel_params(len(forces))
        return {"law": self.name, "kernel_params": [float(v) for v in p]}


def per_gear(value, n_forces: int, what: str) -> np.ndarray:
    """A scalar or one value per MR element, as an array of length n_forces."""
    if np.ndim(value) == 0:
        return np.full(n_forces, float(value))
    arr = np.asarray(value, float)
    if arr.shape != (n_forces,):
        raise ControllerError(f"{what}: expected 1 or {n_forces} values, got {np.shape(value)}")
    return np.array(arr)


def column(law: LawGains | None, key: str, forces, default):
    """``key`` of every MR element from a law's gains, or ``default``."""
    return law.column(key, forces) if law is not None else default


def needs_mr(model) -> str | None:
    """The reason a law that drives MR elements cannot run on ``model``, or None."""
    if not controlled_forces(model):
        return f"model '{model.name}' has no MR element (kind mr_damper or mr_strut) for a voltage law to drive"
    return None


@dataclass(frozen=True)
class LawSpec:
    """A law in the registry: what the command line, the gains files and the kernels know of it.

    Attributes
    ----------
    name : as command lines and gains files name it (``constant:V`` for the family)
    kind : its code in the compiled dispatch (sim.controllers.dispatch)
    summary : one line of help text
    schema : its section of a gains file
    param_length : (n coordinates, MR elements, runway inputs) -> length of its parameter vector
    build : (model, its gains or None) -> Controller
    requires : model -> None, or the reason the law cannot run on it (what the model lacks)
    tunable : whether ``mrgear tune --law`` tunes it
    """

    name: str
    kind: int
    summary: str
    schema: LawSchema
    param_length: Callable[[int, int, int], int]
    build: Callable[[object, LawGains | None], Controller]
    requires: Callable[[object], str | None] = needs_mr
    tunable: bool = False
