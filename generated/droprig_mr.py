"""Numeric model "droprig_mr": Main-gear drop test: MR strut and lift-off tire.

GENERATED FILE - DO NOT EDIT.  Regenerate with `mrgear derive <its source file>`.
Generator:   mrgear derive/codegen.py
Source:      droprig_mr.toml
Source hash: c762ad35b9d43bbbade55b5c02c6c2f71831c894c8face8399b83489d01616a4
SymPy:       1.14.0
Module hash: e2bcf6c68f09db6eb662e323d0ae76379135ccd025a1fbb9a7cddb838a48f369
"""

from collections.abc import Mapping

import numpy as np

MODEL_NAME = "droprig_mr"
SOURCE_SHA256 = "c762ad35b9d43bbbade55b5c02c6c2f71831c894c8face8399b83489d01616a4"
SYMPY_VERSION = "1.14.0"
COORDINATES = ('z1', 'z2')
COORDINATE_LABELS = ('cage', 'wheel')
COORDINATE_UNITS = ('m', 'm')
COORDINATE_ROLES = ('heave', 'unsprung')
INPUTS = ('ground',)
INPUT_LABELS = ('platform',)
INPUT_TRACKS = ('center',)
POINTS = ()
FORCES = ('strut', 'tire')
FORCE_LABELS = ('MR strut', 'tire')
FORCE_GEARS = ('main', 'main')
FORCE_INPUTS = (None, 'ground')
FORCE_KINDS = ('mr_strut', 'tire')
#: [gravity] of the description: parameter names and coordinates (None: no gravity).
GRAVITY = {'acceleration': 'g', 'lift_factor': 'L', 'lift_on': 'z1', 'on': ['z1', 'z2']}
#: [attitude_hold] of the description: the held rotation, its reference and parameter names (None: no hold).
ATTITUDE_HOLD = None
#: (name, group, kind, unit) of every parameter, sorted by name.
PARAMETERS = (
    ('L', 'environment', 'ratio', '-'),
    ('g', 'environment', 'acceleration', 'm/s^2'),
    ('m1', 'rig', 'mass', 'kg'),
    ('m2', 'rig', 'mass', 'kg'),
)


def mass_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Mass matrix M (n x n)."""
    m1 = p["m1"]
    m2 = p["m2"]
    out = np.zeros((2, 2))
    out[0, 0] = m1
    out[1, 1] = m2
    return out


def damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Viscous damping matrix C (n x n), MR dampers excluded."""
    out = np.zeros((2, 2))
    return out


def stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Stiffness matrix K (n x n)."""
    out = np.zeros((2, 2))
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
    L = p["L"]
    g = p["g"]
    m1 = p["m1"]
    m2 = p["m2"]
    _t0 = g*m1
    _t1 = g*m2
    out = np.zeros((2, 1))
    out[0, 0] = L*_t0 + L*_t1 - _t0
    out[1, 0] = -_t1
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
        ('m1', '0'),
        ('0', 'm2'),
    ),
    "damping": (
        ('0', '0'),
        ('0', '0'),
    ),
    "stiffness": (
        ('0', '0'),
        ('0', '0'),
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
