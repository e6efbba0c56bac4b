"""What a simulation kernel is specialised to: a model's sizes, element kinds and sparsity.

A :class:`Structure` holds no parameter value.  It is read from the generated
module alone (:mod:`sim.model`): the sizes, the kind of every force element and
the pattern of non-zeros of every matrix the kernel multiplies by.  Patterns are
*structural*: they are found by evaluating the generated matrices at random
positive parameter values, where an entry that is an expression of the
parameters is non-zero with probability one (an entry that vanishes only for
particular values, say ``a - b`` at ``a = b``, stays in the pattern and is
multiplied by its value, zero, at run time).  One kernel therefore serves every
parameter set of the model.

The state of one run (:attr:`Structure.state_names`)::

    x = [q (n), qd (n), y (nm), z (nm), u (nm)]                  ride and drop alike
        + [dissipated (1), external work (1), element work (nf)]  with energy accounting

with ``y, z, u`` the Bouc-Wen states and filtered voltage of the ``nm`` MR
elements (the ones a voltage law drives).  The prescribed inputs of a run are
*channels* sampled on the kernel's half-step grid: the runway displacement of
every input (its rate is the runway velocity) and the lift factor.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model import load_generated

#: Force element kinds that take a voltage (their valve has Bouc-Wen states y, z, u).
MR_KINDS = ("mr_damper", "mr_strut")
#: Force element kinds whose stroke has an end (a strut: gas spring and end stops).
STRUT_KINDS = ("oleo", "mr_strut")


@dataclass(frozen=True)
class Pattern:
    """The non-zeros of a matrix, row-major: ``rows[k], cols[k]`` of entry k."""

    shape: tuple[int, int]
    rows: tuple[int, ...]
    cols: tuple[int, ...]

    @classmethod
    def of(cls, mask: np.ndarray) -> "Pattern":
        rows, cols = np.nonzero(mask)
        return cls(tuple(mask.shape), tuple(int(r) for r in rows), tuple(int(c) for c in cols))

    @property
    def nnz(self) -> int:
        return len(self.rows)

    def values(self, matrix: np.ndarray) -> np.ndarray:
        """The entries of ``matrix`` at this pattern (zeros where the value is zero)."""
        return np.ascontiguousarray(np.asarray(matrix, float)[list(self.rows), list(self.cols)]) if self.nnz else \
            np.zeros(0)

    def covers(self, matrix: np.ndarray) -> bool:
        """Whether every non-zero of ``matrix`` lies in the pattern."""
        mask = np.zeros(self.shape, bool)
        mask[list(self.rows), list(self.cols)] = True
        return not np.any((np.asarray(matrix) != 0) & ~mask)


@dataclass(frozen=True)
class Structure:
    """Sizes, kinds and patterns of one model (see the module docstring)."""

    model: str
    module_sha256: str          # of the generated module's text: part of the kernel's cache key
    coordinates: tuple[str, ...]
    forces: tuple[str, ...]
    inputs: tuple[str, ...]
    kinds: tuple[str, ...]
    G: Pattern                  # n x (2n + nf + 2ng + 2 + 2nh): qdd = G [q, qd, F, xg, xg', 1, lift, r, r']
    S: Pattern                  # nf x n: strokes s = S q + Sg xg
    Sg: Pattern                 # nf x ng
    A: Pattern                  # nf x n: top points
    M: Pattern                  # n x n (the energies)
    K: Pattern
    C: Pattern
    Bg: Pattern                 # n x ng
    Bgd: Pattern
    Kgg: Pattern                # ng x ng
    Cgg: Pattern
    Qg: Pattern                 # n x 1: gravity
    Ql: Pattern                 # n x 1: lift per unit lift factor
    held: tuple[str, ...]       # the held reference attitudes (an attitude hold's; none without one)
    Bh: Pattern                 # n x nh: held reference -> generalized forces
    Bhd: Pattern                # n x nh: its rate
    Khh: Pattern                # nh x nh (the energies)
    Chh: Pattern

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def nf(self) -> int:
        return len(self.forces)

    @property
    def nh(self) -> int:
        return len(self.held)

    @property
    def ng(self) -> int:
        return len(self.inputs)

    @property
    def mr(self) -> tuple[int, ...]:
        """Indices of the force elements a voltage law drives."""
        return tuple(i for i, k in enumerate(self.kinds) if k in MR_KINDS)

    @property
    def nm(self) -> int:
        return len(self.mr)

    @property
    def tires(self) -> tuple[int, ...]:
        return tuple(i for i, k in enumerate(self.kinds) if k == "tire")

    @property
    def struts(self) -> tuple[int, ...]:
        return tuple(i for i, k in enumerate(self.kinds) if k in STRUT_KINDS)

    # --- columns of G
    @property
    def col_force(self) -> int:
        return 2 * self.n

    @property
    def col_ground(self) -> int:
        return 2 * self.n + self.nf

    @property
    def col_ground_rate(self) -> int:
        return 2 * self.n + self.nf + self.ng

    @property
    def col_gravity(self) -> int:
        return 2 * self.n + self.nf + 2 * self.ng

    @property
    def col_lift(self) -> int:
        return self.col_gravity + 1

    @property
    def col_held(self) -> int:
        return self.col_lift + 1

    @property
    def col_held_rate(self) -> int:
        return self.col_held + self.nh

    # --- prescribed input channels
    @property
    def channels(self) -> int:
        """Runway inputs, then the lift factor, then the held reference attitudes."""
        return self.ng + 1 + self.nh

    @property
    def channel_lift(self) -> int:
        return self.ng

    @property
    def channel_held(self) -> int:
        return self.ng + 1

    # --- the state
    def state_size(self, energy: bool) -> int:
        return 2 * self.n + 3 * self.nm + ((2 + self.nf) if energy else 0)

    def state_names(self, energy: bool) -> list[str]:
        names = list(self.coordinates) + [f"{q}_vel" for q in self.coordinates]
        for part in ("y", "z", "u"):
            names += [f"{part}_{self.forces[i]}" for i in self.mr]
        if energy:
            names += ["energy_dissipated", "work_external"] + [f"work_{f}" for f in self.forces]
        return names

    @property
    def has_gravity(self) -> bool:
        return self.Qg.nnz > 0


def _probe_values(parameters) -> dict[str, float]:
    """Random positive values for every parameter (seeded: the same pattern every time)."""
    rng = np.random.default_rng(20261217)
    return {name: float(rng.uniform(0.5, 2.0)) for name, *_ in parameters}


@lru_cache(maxsize=32)
def _structure(name: str, module_sha256: str) -> Structure:
    mod = load_generated(name)
    values = _probe_values(mod.PARAMETERS)
    gravity = mod.GRAVITY
    lift_name = gravity["lift_factor"] if gravity else None
    m = mod.matrices(values)
    if lift_name is not None:
        q_lift = mod.matrices(values | {lift_name: 1.0})["constant_force"][:, 0]
        q_grav = mod.matrices(values | {lift_name: 0.0})["constant_force"][:, 0]
        q_lift = q_lift - q_grav
    else:
        q_grav = m["constant_force"][:, 0]
        q_lift = np.zeros_like(q_grav)
    Minv = np.linalg.inv(m["mass"])
    wide = np.hstack([-m["stiffness"], -m["damping"], m["force_input"], m["ground_displacement_input"],
                      m["ground_velocity_input"], q_grav[:, None], q_lift[:, None], m["hold_input"],
                      m["hold_rate_input"]])
    G = Minv @ wide
    # M^-1 of a block-diagonal M has the pattern of its blocks: take the union of the direct
    # product pattern (what G is for a diagonal M) and any non-zero found numerically.
    G_mask = (G != 0) | ((np.abs(Minv) > 0).astype(float) @ (wide != 0).astype(float) > 0)
    return Structure(
        model=name, module_sha256=module_sha256,
        coordinates=tuple(mod.COORDINATES), forces=tuple(mod.FORCES), inputs=tuple(mod.INPUTS),
        kinds=tuple(mod.FORCE_KINDS),
        G=Pattern.of(G_mask), S=Pattern.of(m["stroke"] != 0), Sg=Pattern.of(m["stroke_ground"] != 0),
        A=Pattern.of(m["top_point"] != 0), M=Pattern.of(m["mass"] != 0), K=Pattern.of(m["stiffness"] != 0),
        C=Pattern.of(m["damping"] != 0), Bg=Pattern.of(m["ground_displacement_input"] != 0),
        Bgd=Pattern.of(m["ground_velocity_input"] != 0), Kgg=Pattern.of(m["ground_stiffness"] != 0),
        Cgg=Pattern.of(m["ground_damping"] != 0), Qg=Pattern.of(q_grav[:, None] != 0),
        Ql=Pattern.of(q_lift[:, None] != 0),
        held=(mod.ATTITUDE_HOLD["reference"],) if mod.ATTITUDE_HOLD else (),
        Bh=Pattern.of(m["hold_input"] != 0), Bhd=Pattern.of(m["hold_rate_input"] != 0),
        Khh=Pattern.of(m["hold_stiffness"] != 0), Chh=Pattern.of(m["hold_damping"] != 0),
    )


def module_digest(name: str) -> str:
    """SHA-256 of the generated module's text (it changes with any edit of the description)."""
    mod = load_generated(name)
    digest = getattr(mod, "_mrgear_text_sha256", None)  # a module object is replaced when its file changes
    if digest is None:
        with open(mod.__file__, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        mod._mrgear_text_sha256 = digest
    return digest


def structure(name: str) -> Structure:
    """The structure of generated model ``name``."""
    return _structure(name, module_digest(name))
