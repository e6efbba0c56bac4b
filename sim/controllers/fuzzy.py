"""Mamdani fuzzy voltage law, paper.md §5.4 with the paper's rule table, its universes scaled to each element.

Inputs: displacement (m) and velocity (m/s) of the MR element's top point,
scaled onto the universes [-1, 1] and [-10, 10] (the paper's, in m and m/s) by
each element's ``x_scale`` and ``v_scale`` and clipped to them.  Seven evenly
spaced triangular sets per input (end sets are shoulders); output sets ZE, PS,
PM, PB, triangles with peaks at 0, 5/3, 10/3, 5 on [0, 5], scaled onto
[0, vmax] V.  AND = min, implication = min, aggregation = max, centroid
defuzzification.  The paper's scales are 1 m, 10 m/s and 5 V; a model without
its own (``[fuzzy.<element>]`` in its gains file) gets them sized from a passive
run of the case (:data:`SIZING`).

Two implementations, checked against each other and against scikit-fuzzy
(tests/fuzzy_test.py):

* :func:`mamdani_voltage` (numba, used by the kernel): the aggregated output
  is ``max_k min(h_k, tri_k(u))``, piecewise linear with breakpoints that can
  be listed in closed form (set peaks, clip points, crossings of neighbouring
  sets).  Evaluating it there and integrating trapezoid by trapezoid, between
  one output peak and the next, gives the *exact* continuous centroid, in
  about 150 flops, so the compiled kernel runs
  the true inference at every sample rather than an interpolated surface (a
  bilinear surface needs a grid of millions of points to stay within 1e-3 V,
  because the surface kinks along the diagonals where two memberships are equal);
* :func:`infer` (numpy): the textbook route, aggregation sampled on a dense
  output universe, centroid of the sampled function.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from numba import njit

from .base import SAMPLE_OPTIONS, M_TOP, M_TOP_VEL, Controller, ControllerError, LawSpec, controlled_forces, per_gear
from .schema import LawGains, LawSchema

KIND = 2

INPUT_SETS = ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")
OUTPUT_SETS = ("ZE", "PS", "PM", "PB")
X_UNIVERSE = (-1.0, 1.0)     # m
V_UNIVERSE = (-10.0, 10.0)   # m/s
U_UNIVERSE = (0.0, 5.0)      # V

# The rule table: rows are the displacement's set, columns the velocity's (paper.md §5); the
# paper's PK and PO are PS and PM (paper.md §2.6).
TABLE1 = (
    ("PB", "PB", "PB", "PM", "ZE", "ZE", "ZE"),
    ("PB", "PB", "PB", "PS", "ZE", "ZE", "PS"),
    ("PB", "PB", "PB", "ZE", "ZE", "PS", "PM"),
    ("PB", "PB", "PS", "ZE", "PS", "PM", "PB"),
    ("PM", "PM", "ZE", "ZE", "PB", "PB", "PB"),
    ("PS", "ZE", "ZE", "PS", "PB", "PB", "PB"),
    ("ZE", "ZE", "ZE", "PM", "PB", "PB", "PB"),
)

#: Output universe resolution of the numpy inference (and of the scikit-fuzzy check).
OUTPUT_POINTS = 2001


def triangles(values: np.ndarray, lo: float, hi: float, count: int) -> np.ndarray:
    """Membership of ``values`` in ``count`` evenly spaced triangles on [lo, hi].

    Each set peaks at its own point and falls to zero at its neighbours' peaks;
    the end sets are shoulders (1 beyond the universe ends).  Returns shape
    (count, len(values)).
    """
    c = np.linspace(lo, hi, count)
    width = c[1] - c[0]
    values = np.clip(np.atleast_1d(values), lo, hi)
    return np.clip(1.0 - np.abs(values[None, :] - c[:, None]) / width, 0.0, 1.0)


def rule_matrix() -> np.ndarray:
    """The rule table as output-set indices, shape (7, 7) [displacement, velocity]."""
    return np.array([[OUTPUT_SETS.index(cell) for cell in row] for row in TABLE1], dtype=np.int64)


RULES = rule_matrix()


def piecewise_linear_centroid(u: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Centroid of the piecewise-linear function through (u, mu[k]) for each row k.

    Exact area and first moment of each trapezoid between grid points.
    """
    du = np.diff(u)
    m0, m1 = mu[:, :-1], mu[:, 1:]
    area = 0.5 * du * (m0 + m1)
    moment = du * (m0 * (2 * u[:-1] + u[1:]) + m1 * (u[:-1] + 2 * u[1:])) / 6.0
    return moment.sum(axis=1) / area.sum(axis=1)


def set_strengths(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Firing strength of each output set, shape (4, N) (AND = min, aggregation = max)."""
    mx = triangles(x, *X_UNIVERSE, len(INPUT_SETS))
    mv = triangles(v, *V_UNIVERSE, len(INPUT_SETS))
    firing = np.minimum(mx[:, None, :], mv[None, :, :])  # (7, 7, N)
    return np.stack([firing[RULES == k].max(axis=0) for k in range(len(OUTPUT_SETS))])


def infer(x, v, gain_x: float = 1.0, gain_v: float = 1.0, points: int = OUTPUT_POINTS) -> np.ndarray:
    """Mamdani inference on a sampled output universe (numpy route); voltage in V."""
    x = np.clip(np.asarray(x, float) * gain_x, *X_UNIVERSE)
    v = np.clip(np.asarray(v, float) * gain_v, *V_UNIVERSE)
    x, v = np.broadcast_arrays(x, v)
    shape = x.shape
    strength = set_strengths(x.ravel(), v.ravel())
    u = np.linspace(*U_UNIVERSE, points)
    mu = triangles(u, *U_UNIVERSE, len(OUTPUT_SETS))
    aggregated = np.max(np.minimum(strength[:, :, None], mu[:, None, :]), axis=0)  # implication = min
    return piecewise_linear_centroid(u, aggregated).reshape(shape)


@njit(**SAMPLE_OPTIONS)
def _position(val, lo, hi, count):
    """``(i, frac)``: ``val`` (clipped to [lo, hi]) lies between the peaks of sets i and i + 1 of ``count`` evenly
    spaced triangles on [lo, hi], ``frac`` of the way; its memberships are 1 - frac in set i and frac in set i + 1
    (and zero in every other: the triangles reach their neighbours' peaks, shoulders at the ends)."""
    pos = (min(max(val, lo), hi) - lo) * (count - 1) / (hi - lo)
    if not pos >= 0.0:  # not a number (the kernels stop before a law sees one): never an index out of range
        pos = 0.0
    i = min(int(pos), count - 2)
    return i, pos - i


@njit(**SAMPLE_OPTIONS)
def _fire(rules, i, j, strength, work, h):
    """Rule (i, j) fires at ``strength``: its output set's strength is the largest of its rules' (max aggregation)."""
    k = h + int(rules[i, j])
    if strength > work[k]:
        work[k] = strength


@njit(**SAMPLE_OPTIONS)
def _between_peaks(a, b):
    """Area and first moment over t in [0, 1] of ``max(min(a, 1 - t), min(b, t))``, in closed form.

    That is the aggregated output between two neighbouring output peaks, in units of their spacing
    (t = 0 at the first), where only the falling edge of the first set (strength ``a``) and the rising
    edge of the second (strength ``b``) are non-zero.  With A = min(a, 1 - t) and B = min(b, t),
    max(A, B) = A + B - min(A, B), and min(A, B) = min(c, t, 1 - t) with c = min(a, b): a tent clipped at
    c, symmetric about t = 1/2 (its moment is half its area).  So, exactly (0 <= a, b <= 1):

    * area = (a - a^2/2) + (b - b^2/2) - tent, with tent = c - c^2 for c < 1/2, else 1/4;
    * moment = (a/2 - a^2/2 + a^3/6) + (b/2 - b^3/6) - tent/2.

    It is the sum of trapezoids between the function's kinks, without finding and sorting the kinks
    (tests/fuzzy_test.py checks it against that sum and against scikit-fuzzy).
    """
    c = min(a, b)
    tent = c - c * c if c < 0.5 else 0.25
    area = a - 0.5 * a * a + b - 0.5 * b * b - tent
    moment = 0.5 * a - 0.5 * a * a + a * a * a / 6.0 + 0.5 * b - b * b * b / 6.0 - 0.5 * tent
    return area, moment


#: Length of the work buffer :func:`mamdani_voltage` needs (the output sets' strengths).
WORK_LENGTH = 4


@njit(**SAMPLE_OPTIONS)
def mamdani_voltage(x, v, rules, work, at):
    """Exact Mamdani output (V) for inputs already scaled: x in m, v in m/s.

    ``work[at:at + WORK_LENGTH]``: a buffer, so that the law allocates nothing (it runs at
    every controller sample of every run): the four output sets' strengths.  The centroid
    is integrated between neighbouring output peaks (:func:`_between_peaks`).
    """
    h = at  # work[h + k]: strength of output set k
    for k in range(4):
        work[h + k] = 0.0
    i, fx = _position(x, -1.0, 1.0, 7)
    j, fv = _position(v, -10.0, 10.0, 7)
    # the four rules that can fire (AND = min): x in set i or i + 1, v in set j or j + 1
    _fire(rules, i, j, min(1.0 - fx, 1.0 - fv), work, h)
    _fire(rules, i, j + 1, min(1.0 - fx, fv), work, h)
    _fire(rules, i + 1, j, min(fx, 1.0 - fv), work, h)
    _fire(rules, i + 1, j + 1, min(fx, fv), work, h)
    width = 5.0 / 3.0  # the output peaks' spacing on [0, 5]
    area = 0.0
    moment = 0.0
    for k in range(3):
        a_t, m_t = _between_peaks(work[h + k], work[h + k + 1])
        area += width * a_t
        moment += width * (k * width * a_t + width * m_t)
    return moment / area


@njit(error_model="numpy")
def _exact_voltages(x, v, rules, out):
    work = np.empty(WORK_LENGTH)
    for i in range(x.shape[0]):
        out[i] = mamdani_voltage(x[i], v[i], rules, work, 0)


def exact_voltage(x, v, gain_x: float = 1.0, gain_v: float = 1.0) -> np.ndarray:
    """:func:`mamdani_voltage` over arrays (the kernel's law, from Python)."""
    x, v = np.broadcast_arrays(np.asarray(x, float) * gain_x, np.asarray(v, float) * gain_v)
    out = np.empty(x.size)
    _exact_voltages(np.ascontiguousarray(x.ravel()), np.ascontiguousarray(v.ravel()), RULES.astype(np.float64), out)
    return out.reshape(x.shape)


@lru_cache(maxsize=2)
def control_surface(nx: int = 81, nv: int = 81) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x grid, v grid, voltage[x, v]) over both universes (paper.md §7 for the paper's universes)."""
    xs = np.linspace(*X_UNIVERSE, nx)
    vs = np.linspace(*V_UNIVERSE, nv)
    X, V = np.meshgrid(xs, vs, indexing="ij")
    return xs, vs, exact_voltage(X, V)


@njit(**SAMPLE_OPTIONS)
def command(p, table, meas, work, at, vcmd):
    """p = [1/x_scale_i, 10/v_scale_i, vmax_i/5 for each element i]: inputs scaled onto the universes, output onto [0, vmax_i]."""
    for i in range(vcmd.shape[0]):
        vcmd[i] = p[3 * i + 2] * mamdani_voltage(p[3 * i] * meas[M_TOP, i], p[3 * i + 1] * meas[M_TOP_VEL, i], table,
                                                 work, at)


#: The paper's universes: the top point's displacement (m) and velocity (m/s) at the inputs' ends,
#: and the output's end (V).  A model's own scales are in its gains file, or sized by SIZING.
PAPER_SCALES = {"x_scale": X_UNIVERSE[1], "v_scale": V_UNIVERSE[1], "vmax": U_UNIVERSE[1]}
SIZING = ("x_scale = the largest |top displacement from its reference| and v_scale = the largest |top velocity| of "
          "each MR element in a passive run of the same case, so that the passive motion spans the universes; "
          "vmax = 5 V")
#: Tuning: log10 of each scale within this many decades of its sized value, and vmax in [0, 5] V.
DECADES_BELOW, DECADES_ABOVE = 2.0, 1.0


@dataclass(frozen=True)
class FuzzyController(Controller):
    """Mamdani law of paper.md §5 with the universes scaled to each MR element.

    ``x_scale`` (m) and ``v_scale`` (m/s): the top point's displacement and velocity
    that reach the input universes' ends (the PB sets); ``vmax`` (V): the output
    universe's end.  Scalars apply to every element.  ``None`` scales are sized
    from a passive run of the case about to run (:data:`SIZING`; sim.simulate and
    sim.drop do it).  The paper's universes are 1 m, 10 m/s and 5 V.
    """

    x_scale: tuple | float | None = None
    v_scale: tuple | float | None = None
    vmax: tuple | float = U_UNIVERSE[1]

    name = "fuzzy"

    @property
    def sized(self) -> bool:
        return self.x_scale is not None and self.v_scale is not None

    def with_scales(self, x_scale, v_scale) -> "FuzzyController":
        return replace(self, x_scale=tuple(float(v) for v in x_scale), v_scale=tuple(float(v) for v in v_scale))

    def kernel_kind(self) -> int:
        return KIND

    def kernel_params(self, n_mr: int) -> np.ndarray:
        if not self.sized:
            raise ControllerError("fuzzy: the universes' scales are not sized yet (a passive run sizes them)")
        x = per_gear(self.x_scale, n_mr, "FuzzyController.x_scale")
        v = per_gear(self.v_scale, n_mr, "FuzzyController.v_scale")
        u = per_gear(self.vmax, n_mr, "FuzzyController.vmax")
        if not (np.all(x > 0) and np.all(v > 0) and np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise ControllerError(f"fuzzy: scales must be positive finite numbers (x_scale {x}, v_scale {v})")
        return np.column_stack([X_UNIVERSE[1] / x, V_UNIVERSE[1] / v, u / U_UNIVERSE[1]]).ravel()

    def kernel_table(self) -> np.ndarray:
        return RULES.astype(np.float64)

    # --- tuning: log10 of both scales and vmax of each element in turn
    def bounds(self, n_mr: int) -> tuple[np.ndarray, np.ndarray]:
        x = np.log10(per_gear(self.x_scale, n_mr, "x_scale"))
        v = np.log10(per_gear(self.v_scale, n_mr, "v_scale"))
        lower = np.column_stack([x - DECADES_BELOW, v - DECADES_BELOW, np.zeros(n_mr)]).ravel()
        upper = np.column_stack([x + DECADES_ABOVE, v + DECADES_ABOVE, np.full(n_mr, U_UNIVERSE[1])]).ravel()
        return lower, upper

    @staticmethod
    def vector_names(forces) -> list[str]:
        return [f"{k}_{f}" for f in forces for k in ("log10_x_scale", "log10_v_scale", "vmax")]

    def vector(self, n_mr: int) -> np.ndarray:
        return np.column_stack([np.log10(per_gear(self.x_scale, n_mr, "x")), np.log10(per_gear(self.v_scale, n_mr, "v")),
                                per_gear(self.vmax, n_mr, "vmax")]).ravel()

    def from_vector(self, vec) -> "FuzzyController":
        rows = np.reshape(np.asarray(vec, float), (-1, 3))
        return replace(self, x_scale=tuple(10.0 ** rows[:, 0]), v_scale=tuple(10.0 ** rows[:, 1]),
                       vmax=tuple(rows[:, 2]))

    def to_gains(self, forces) -> LawGains:
        n = len(forces)
        x, v, u = (per_gear(a, n, k) for a, k in ((self.x_scale, "x"), (self.v_scale, "v"), (self.vmax, "vmax")))
        return LawGains("fuzzy", {f: {"x_scale": float(a), "v_scale": float(b), "vmax": float(c)}
                                  for f, a, b, c in zip(forces, x, v, u)})

    def settings(self, forces) -> dict:
        if not self.sized:
            return {"law": self.name, "scales": f"sized at run time: {SIZING}"}
        return {"law": self.name, **self.to_gains(forces).per_force, "sample_rate_hz": self.sample_rate}


def size_from(controller: FuzzyController, top_peak: np.ndarray, vel_peak: np.ndarray, forces) -> FuzzyController:
    """The controller with its scales sized by :data:`SIZING` from a passive run's peaks (m, m/s) per MR element."""
    quiet = [f for f, a, b in zip(forces, top_peak, vel_peak) if not (a > 0 and b > 0)]
    if quiet:
        raise ControllerError(f"fuzzy: cannot size the universes: the passive run does not move MR element(s) "
                              f"{quiet} (give x_scale and v_scale in the gains file's [fuzzy.<element>])")
    return controller.with_scales(top_peak, vel_peak)


def _build(model, law: LawGains | None) -> FuzzyController:
    if law is None:
        return FuzzyController()
    forces = controlled_forces(model)
    return FuzzyController(x_scale=law.column("x_scale", forces), v_scale=law.column("v_scale", forces),
                           vmax=law.column("vmax", forces))


SPEC = LawSpec("fuzzy", KIND, "Mamdani fuzzy law of the paper's rule table on each element's top-point displacement and velocity; "
               "universes scaled per element from the gains file, or sized from a passive run",
               LawSchema(per_force=(("x_scale", 1e-12, None), ("v_scale", 1e-12, None), ("vmax", 0.0, U_UNIVERSE[1]))),
               lambda n, nm, ng: 3 * nm, _build, tunable=True)
