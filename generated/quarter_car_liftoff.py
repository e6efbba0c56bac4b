"""Numeric model "quarter_car_liftoff": 2-DOF quarter car with an MR damper and a tire that can leave the road.

GENERATED FILE - DO NOT EDIT.  Regenerate with `mrgear derive <its source file>`.
Generator:   mrgear derive/codegen.py
Source:      quarter_car_liftoff.toml
Source hash: e43cb8b1e1df7e142c9d693b395457bc7c1cbcd19246a2c72e6a7c81f52d01a0
SymPy:       1.14.0
Module hash: 47a6090122962b7f5ca467b42f67bd7547ad94ff489d473c0dac1520687a196e
"""

from collections.abc import Mapping

import numpy as np

MODEL_NAME = "quarter_car_liftoff"
SOURCE_SHA256 = "e43cb8b1e1df7e142c9d693b395457bc7c1cbcd19246a2c72e6a7c81f52d01a0"
SYMPY_VERSION = "1.14.0"
COORDINATES = ('zs', 'zu')
COORDINATE_LABELS = ('body', 'wheel')
COORDINATE_UNITS = ('m', 'm')
COORDINATE_ROLES = ('heave', 'unsprung')
INPUTS = ('zr',)
INPUT_LABELS = ('road',)
INPUT_TRACKS = ('center',)
POINTS = ()
FORCES = ('mr', 'tire')
FORCE_LABELS = ('MR damper', 'tire')
FORCE_GEARS = ('MR damper', 'tire')
FORCE_INPUTS = ('zr', 'zr')
FORCE_KINDS = ('mr_damper', 'tire')
#: [gravity] of the description: parameter names and coordinates (None: no gravity).
GRAVITY = {'acceleration': 'g', 'lift_factor': None, 'lift_on': None, 'on': ['zs', 'zu']}
#: [attitude_hold] of the description: the held rotation, its reference and parameter names (None: no hold).
ATTITUDE_HOLD = None
#: (name, group, kind, unit) of every parameter, sorted by name.
PARAMETERS = (
    ('cs', 'suspension', 'damping', 'N s/m'),
    ('g', 'environment', 'acceleration', 'm/s^2'),
    ('ks', 'suspension', 'stiffness', 'N/m'),
    ('ms', 'body', 'mass', 'kg'),
    ('mu', 'wheel', 'mass', 'kg'),
)


def mass_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Mass matrix M (n x n)."""
    ms = p["ms"]
    mu = p["mu"]
    out = np.zeros((2, 2))
    out[0, 0] = ms
    out[1, 1] = mu
    return out


def damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Viscous damping matrix C (n x n), MR dampers excluded."""
    cs = p["cs"]
    _t0 = -cs
    out = np.zeros((2, 2))
    out[0, 0] = cs
    out[0, 1] = _t0
    out[1, 0] = _t0
    out[1, 1] = cs
    return out


def stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Stiffness matrix K (n x n)."""
    ks = p["ks"]
    _t0 = -ks
    out = np.zeros((2, 2))
    out[0, 0] = ks
    out[0, 1] = _t0
    out[1, 0] = _t0
    out[1, 1] = ks
    return out


def force_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_F (n x forces): force element forces -> generalized forces."""
    out = np.zeros((2, 2))
    out[0, 0] = -1
    out[1, 0] = 1
    out[1, 1] = -1
    return out


def ground_displacement_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_g (n x inputs): runway displacement -> generalized forces."""
    out = np.zeros((2, 1))
    return out


def ground_velocity_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_gd (n x inputs): runway velocity -> generalized forces."""
    out = np.zeros((2, 1))
    return out


def point_displacement_matrix(p: Mapping[str, float]) -> np.ndarray:
    """P (points x n): point displacements = P q."""
    out = np.zeros((0, 2))
    return out


def stroke_matrix(p: Mapping[str, float]) -> np.ndarray:
    """S (forces x n): strokes s = S q (extension positive, paper.md §3)."""
    out = np.zeros((2, 2))
    out[0, 0] = 1
    out[0, 1] = -1
    out[1, 1] = 1
    return out


def top_point_matrix(p: Mapping[str, float]) -> np.ndarray:
    """A (forces x n): displacement of each force element's top point = A q."""
    out = np.zeros((2, 2))
    out[0, 0] = 1
    out[1, 1] = 1
    return out


def input_position_matrix(p: Mapping[str, float]) -> np.ndarray:
    """x (inputs x 1): longitudinal position of each runway input, m forward."""
    out = np.zeros((1, 1))
    return out


def constant_force_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Q_0 (n x 1): constant generalized forces, gravity and lift (zero without [gravity])."""
    g = p["g"]
    ms = p["ms"]
    mu = p["mu"]
    out = np.zeros((2, 1))
    out[0, 0] = -g*ms
    out[1, 0] = -g*mu
    return out


def stroke_ground_matrix(p: Mapping[str, float]) -> np.ndarray:
    """S_g (forces x inputs): strokes s = S q + S_g x_g (a tire's stroke includes the ground)."""
    out = np.zeros((2, 1))
    out[1, 0] = -1
    return out


def ground_stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """K_gg (inputs x inputs): d2V/dx_g2, the springs' ground-ground block (energy balance)."""
    out = np.zeros((1, 1))
    return out


def ground_damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """C_gg (inputs x inputs): d2D/dx_g'2, the dampers' ground-ground block (energy balance)."""
    out = np.zeros((1, 1))
    return out


def hold_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_h (n x held): held reference attitude -> generalized forces (no columns without [attitude_hold])."""
    out = np.zeros((2, 0))
    return out


def hold_rate_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_hd (n x held): held reference rate -> generalized forces."""
    out = np.zeros((2, 0))
    return out


def hold_stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """K_hh (held x held): d2V/dr2, the hold spring's reference-reference block (energy balance)."""
    out = np.zeros((0, 0))
    return out


def hold_damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """C_hh (held x held): d2D/dr'2, the hold damper's reference-reference block (energy balance)."""
    out = np.zeros((0, 0))
    return out


#: M, C, K as SymPy strings (read them with derive.expressions.parse), for symbolic comparisons.
SYMBOLIC = {
    "mass": (
        ('ms', '0'),
        ('0', 'mu'),
    ),
    "damping": (
        ('cs', '-cs'),
        ('-cs', 'cs'),
    ),
    "stiffness": (
        ('ks', '-ks'),
        ('-ks', 'ks'),
    ),
}


def matrices(p: Mapping[str, float]) -> dict[str, np.ndarray]:
    """All matrices above, keyed by function name without "_matrix"."""
    return {
        "mass": mass_matrix(p),
        "damping": damping_matrix(p),
        "stiffness": stiffness_matrix(p),
        "force_input": force_input_matrix(p),
        "ground_displacement_input": ground_displacement_input_matrix(p),
        "ground_velocity_input": ground_velocity_input_matrix(p),
        "point_displacement": point_displacement_matrix(p),
        "stroke": stroke_matrix(p),
        "top_point": top_point_matrix(p),
        "input_position": input_position_matrix(p),
        "constant_force": constant_force_matrix(p),
        "stroke_ground": stroke_ground_matrix(p),
        "ground_stiffness": ground_stiffness_matrix(p),
        "ground_damping": ground_damping_matrix(p),
        "hold_input": hold_input_matrix(p),
        "hold_rate_input": hold_rate_input_matrix(p),
        "hold_stiffness": hold_stiffness_matrix(p),
        "hold_damping": hold_damping_matrix(p),
    }
