"""Numeric model "aircraft10_oleo": 10-DOF fighter jet at touchdown: oleo struts with metering pins and lift-off tires.

GENERATED FILE - DO NOT EDIT.  Regenerate with `mrgear derive <its source file>`.
Generator:   mrgear derive/codegen.py
Source:      aircraft10_oleo.toml
Source hash: 8cd860e6b987912fade03984b8239ffe749934e42b8dfe93a1abfa5197b72c62
SymPy:       1.14.0
Module hash: 1775ba217962ce4789e229fa418b266dd82974de09e5dc2a5b3b72a69c61b604
"""

from collections.abc import Mapping

import numpy as np

MODEL_NAME = "aircraft10_oleo"
SOURCE_SHA256 = "8cd860e6b987912fade03984b8239ffe749934e42b8dfe93a1abfa5197b72c62"
SYMPY_VERSION = "1.14.0"
COORDINATES = ('xp1', 'xp2', 'xk1', 'xk2', 'x', 'theta', 'beta', 'xt1', 'xt2', 'xt3')
COORDINATE_LABELS = ('pilot 1', 'pilot 2', 'seat 1', 'seat 2', 'bounce', 'pitch', 'roll', 'front gear', 'rear-left gear', 'rear-right gear')
COORDINATE_UNITS = ('m', 'm', 'm', 'm', 'm', 'rad', 'rad', 'm', 'm', 'm')
COORDINATE_ROLES = ('occupant', 'occupant', 'seat', 'seat', 'heave', 'pitch', 'roll', 'unsprung', 'unsprung', 'unsprung')
INPUTS = ('xg1', 'xg2', 'xg3')
INPUT_LABELS = ('front runway', 'rear-left runway', 'rear-right runway')
INPUT_TRACKS = ('center', 'left', 'right')
POINTS = ('seat1_attach', 'seat2_attach', 'front_attach', 'rear_left_attach', 'rear_right_attach')
FORCES = ('front', 'rear_left', 'rear_right', 'front_tire', 'rear_left_tire', 'rear_right_tire')
FORCE_LABELS = ('front oleo strut', 'rear-left oleo strut', 'rear-right oleo strut', 'front tire', 'rear-left tire', 'rear-right tire')
FORCE_GEARS = ('front gear', 'rear-left gear', 'rear-right gear', 'front gear', 'rear-left gear', 'rear-right gear')
FORCE_INPUTS = ('xg1', 'xg2', 'xg3', 'xg1', 'xg2', 'xg3')
FORCE_KINDS = ('oleo', 'oleo', 'oleo', 'tire', 'tire', 'tire')
#: [gravity] of the description: parameter names and coordinates (None: no gravity).
GRAVITY = {'acceleration': 'g', 'lift_factor': 'L', 'lift_on': 'x', 'on': ['xp1', 'xp2', 'xk1', 'xk2', 'x', 'xt1', 'xt2', 'xt3']}
#: [attitude_hold] of the description: the held rotation, its reference and parameter names (None: no hold).
ATTITUDE_HOLD = {'on': 'theta', 'reference': 'theta_held', 'stiffness': 'k_hold', 'damping': 'c_hold'}
#: (name, group, kind, unit) of every parameter, sorted by name.
PARAMETERS = (
    ('I_pitch', 'airframe', 'inertia', 'kg m^2'),
    ('I_roll', 'airframe', 'inertia', 'kg m^2'),
    ('L', 'environment', 'ratio', '-'),
    ('M', 'airframe', 'mass', 'kg'),
    ('a', 'geometry', 'length', 'm'),
    ('b', 'geometry', 'length', 'm'),
    ('c_hold', 'attitude_hold', 'damping', 'N m s/rad'),
    ('ck1', 'seats', 'damping', 'N s/m'),
    ('ck2', 'seats', 'damping', 'N s/m'),
    ('cp1', 'pilots', 'damping', 'N s/m'),
    ('cp2', 'pilots', 'damping', 'N s/m'),
    ('d', 'geometry', 'length', 'm'),
    ('e', 'geometry', 'length', 'm'),
    ('g', 'environment', 'acceleration', 'm/s^2'),
    ('k', 'geometry', 'length', 'm'),
    ('k_hold', 'attitude_hold', 'stiffness', 'N m/rad'),
    ('kk1', 'seats', 'stiffness', 'N/m'),
    ('kk2', 'seats', 'stiffness', 'N/m'),
    ('kp1', 'pilots', 'stiffness', 'N/m'),
    ('kp2', 'pilots', 'stiffness', 'N/m'),
    ('l', 'geometry', 'length', 'm'),
    ('mk1', 'seats', 'mass', 'kg'),
    ('mk2', 'seats', 'mass', 'kg'),
    ('mp1', 'pilots', 'mass', 'kg'),
    ('mp2', 'pilots', 'mass', 'kg'),
    ('mt1', 'gear', 'mass', 'kg'),
    ('mt2', 'gear', 'mass', 'kg'),
    ('mt3', 'gear', 'mass', 'kg'),
)


def mass_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Mass matrix M (n x n)."""
    I_pitch = p["I_pitch"]
    I_roll = p["I_roll"]
    M = p["M"]
    mk1 = p["mk1"]
    mk2 = p["mk2"]
    mp1 = p["mp1"]
    mp2 = p["mp2"]
    mt1 = p["mt1"]
    mt2 = p["mt2"]
    mt3 = p["mt3"]
    out = np.zeros((10, 10))
    out[0, 0] = mp1
    out[1, 1] = mp2
    out[2, 2] = mk1
    out[3, 3] = mk2
    out[4, 4] = M
    out[5, 5] = I_pitch
    out[6, 6] = I_roll
    out[7, 7] = mt1
    out[8, 8] = mt2
    out[9, 9] = mt3
    return out


def damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Viscous damping matrix C (n x n), MR dampers excluded."""
    c_hold = p["c_hold"]
    ck1 = p["ck1"]
    ck2 = p["ck2"]
    cp1 = p["cp1"]
    cp2 = p["cp2"]
    k = p["k"]
    l = p["l"]
    _t0 = -cp1
    _t1 = -cp2
    _t2 = -ck1
    _t3 = ck1*l
    _t4 = -ck2
    _t5 = ck2*k
    _t6 = -_t3 - _t5
    out = np.zeros((10, 10))
    out[0, 0] = cp1
    out[0, 2] = _t0
    out[1, 1] = cp2
    out[1, 3] = _t1
    out[2, 0] = _t0
    out[2, 2] = ck1 + cp1
    out[2, 4] = _t2
    out[2, 5] = _t3
    out[3, 1] = _t1
    out[3, 3] = ck2 + cp2
    out[3, 4] = _t4
    out[3, 5] = _t5
    out[4, 2] = _t2
    out[4, 3] = _t4
    out[4, 4] = ck1 + ck2
    out[4, 5] = _t6
    out[5, 2] = _t3
    out[5, 3] = _t5
    out[5, 4] = _t6
    out[5, 5] = c_hold + ck1*l**2 + ck2*k**2
    return out


def stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Stiffness matrix K (n x n)."""
    k = p["k"]
    k_hold = p["k_hold"]
    kk1 = p["kk1"]
    kk2 = p["kk2"]
    kp1 = p["kp1"]
    kp2 = p["kp2"]
    l = p["l"]
    _t0 = -kp1
    _t1 = -kp2
    _t2 = -kk1
    _t3 = kk1*l
    _t4 = -kk2
    _t5 = k*kk2
    _t6 = -_t3 - _t5
    out = np.zeros((10, 10))
    out[0, 0] = kp1
    out[0, 2] = _t0
    out[1, 1] = kp2
    out[1, 3] = _t1
    out[2, 0] = _t0
    out[2, 2] = kk1 + kp1
    out[2, 4] = _t2
    out[2, 5] = _t3
    out[3, 1] = _t1
    out[3, 3] = kk2 + kp2
    out[3, 4] = _t4
    out[3, 5] = _t5
    out[4, 2] = _t2
    out[4, 3] = _t4
    out[4, 4] = kk1 + kk2
    out[4, 5] = _t6
    out[5, 2] = _t3
    out[5, 3] = _t5
    out[5, 4] = _t6
    out[5, 5] = k**2*kk2 + k_hold + kk1*l**2
    return out


def force_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_F (n x forces): force element forces -> generalized forces."""
    a = p["a"]
    b = p["b"]
    d = p["d"]
    e = p["e"]
    _t0 = -b
    out = np.zeros((10, 6))
    out[4, 0] = -1
    out[4, 1] = -1
    out[4, 2] = -1
    out[5, 0] = a
    out[5, 1] = _t0
    out[5, 2] = _t0
    out[6, 1] = d
    out[6, 2] = -e
    out[7, 0] = 1
    out[7, 3] = -1
    out[8, 1] = 1
    out[8, 4] = -1
    out[9, 2] = 1
    out[9, 5] = -1
    return out


def ground_displacement_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_g (n x inputs): runway displacement -> generalized forces."""
    out = np.zeros((10, 3))
    return out


def ground_velocity_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_gd (n x inputs): runway velocity -> generalized forces."""
    out = np.zeros((10, 3))
    return out


def point_displacement_matrix(p: Mapping[str, float]) -> np.ndarray:
    """P (points x n): point displacements = P q."""
    a = p["a"]
    b = p["b"]
    d = p["d"]
    e = p["e"]
    k = p["k"]
    l = p["l"]
    out = np.zeros((5, 10))
    out[0, 4] = 1
    out[0, 5] = -l
    out[1, 4] = 1
    out[1, 5] = -k
    out[2, 4] = 1
    out[2, 5] = -a
    out[3, 4] = 1
    out[3, 5] = b
    out[3, 6] = -d
    out[4, 4] = 1
    out[4, 5] = b
    out[4, 6] = e
    return out


def stroke_matrix(p: Mapping[str, float]) -> np.ndarray:
    """S (forces x n): strokes s = S q (extension positive, paper.md §3)."""
    a = p["a"]
    b = p["b"]
    d = p["d"]
    e = p["e"]
    out = np.zeros((6, 10))
    out[0, 4] = 1
    out[0, 5] = -a
    out[0, 7] = -1
    out[1, 4] = 1
    out[1, 5] = b
    out[1, 6] = -d
    out[1, 8] = -1
    out[2, 4] = 1
    out[2, 5] = b
    out[2, 6] = e
    out[2, 9] = -1
    out[3, 7] = 1
    out[4, 8] = 1
    out[5, 9] = 1
    return out


def top_point_matrix(p: Mapping[str, float]) -> np.ndarray:
    """A (forces x n): displacement of each force element's top point = A q."""
    a = p["a"]
    b = p["b"]
    d = p["d"]
    e = p["e"]
    out = np.zeros((6, 10))
    out[0, 4] = 1
    out[0, 5] = -a
    out[1, 4] = 1
    out[1, 5] = b
    out[1, 6] = -d
    out[2, 4] = 1
    out[2, 5] = b
    out[2, 6] = e
    out[3, 7] = 1
    out[4, 8] = 1
    out[5, 9] = 1
    return out


def input_position_matrix(p: Mapping[str, float]) -> np.ndarray:
    """x (inputs x 1): longitudinal position of each runway input, m forward."""
    a = p["a"]
    b = p["b"]
    _t0 = -b
    out = np.zeros((3, 1))
    out[0, 0] = a
    out[1, 0] = _t0
    out[2, 0] = _t0
    return out


def constant_force_matrix(p: Mapping[str, float]) -> np.ndarray:
    """Q_0 (n x 1): constant generalized forces, gravity and lift (zero without [gravity])."""
    L = p["L"]
    M = p["M"]
    g = p["g"]
    mk1 = p["mk1"]
    mk2 = p["mk2"]
    mp1 = p["mp1"]
    mp2 = p["mp2"]
    mt1 = p["mt1"]
    mt2 = p["mt2"]
    mt3 = p["mt3"]
    _t0 = g*mp1
    _t1 = g*mp2
    _t2 = g*mk1
    _t3 = g*mk2
    _t4 = M*g
    _t5 = g*mt1
    _t6 = g*mt2
    _t7 = g*mt3
    out = np.zeros((10, 1))
    out[0, 0] = -_t0
    out[1, 0] = -_t1
    out[2, 0] = -_t2
    out[3, 0] = -_t3
    out[4, 0] = L*_t0 + L*_t1 + L*_t2 + L*_t3 + L*_t4 + L*_t5 + L*_t6 + L*_t7 - _t4
    out[7, 0] = -_t5
    out[8, 0] = -_t6
    out[9, 0] = -_t7
    return out


def stroke_ground_matrix(p: Mapping[str, float]) -> np.ndarray:
    """S_g (forces x inputs): strokes s = S q + S_g x_g (a tire's stroke includes the ground)."""
    out = np.zeros((6, 3))
    out[3, 0] = -1
    out[4, 1] = -1
    out[5, 2] = -1
    return out


def ground_stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """K_gg (inputs x inputs): d2V/dx_g2, the springs' ground-ground block (energy balance)."""
    out = np.zeros((3, 3))
    return out


def ground_damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """C_gg (inputs x inputs): d2D/dx_g'2, the dampers' ground-ground block (energy balance)."""
    out = np.zeros((3, 3))
    return out


def hold_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_h (n x held): held reference attitude -> generalized forces (no columns without [attitude_hold])."""
    k_hold = p["k_hold"]
    out = np.zeros((10, 1))
    out[5, 0] = k_hold
    return out


def hold_rate_input_matrix(p: Mapping[str, float]) -> np.ndarray:
    """B_hd (n x held): held reference rate -> generalized forces."""
    c_hold = p["c_hold"]
    out = np.zeros((10, 1))
    out[5, 0] = c_hold
    return out


def hold_stiffness_matrix(p: Mapping[str, float]) -> np.ndarray:
    """K_hh (held x held): d2V/dr2, the hold spring's reference-reference block (energy balance)."""
    k_hold = p["k_hold"]
    out = np.zeros((1, 1))
    out[0, 0] = k_hold
    return out


def hold_damping_matrix(p: Mapping[str, float]) -> np.ndarray:
    """C_hh (held x held): d2D/dr'2, the hold damper's reference-reference block (energy balance)."""
    c_hold = p["c_hold"]
    out = np.zeros((1, 1))
    out[0, 0] = c_hold
    return out


#: M, C, K as SymPy strings (read them with derive.expressions.parse), for symbolic comparisons.
SYMBOLIC = {
    "mass": (
        ('mp1', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', 'mp2', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', 'mk1', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', 'mk2', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', 'M', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', 'I_pitch', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', 'I_roll', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', 'mt1', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', 'mt2', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', 'mt3'),
    ),
    "damping": (
        ('cp1', '0', '-cp1', '0', '0', '0', '0', '0', '0', '0'),
        ('0', 'cp2', '0', '-cp2', '0', '0', '0', '0', '0', '0'),
        ('-cp1', '0', 'ck1 + cp1', '0', '-ck1', 'ck1*l', '0', '0', '0', '0'),
        ('0', '-cp2', '0', 'ck2 + cp2', '-ck2', 'ck2*k', '0', '0', '0', '0'),
        ('0', '0', '-ck1', '-ck2', 'ck1 + ck2', '-ck1*l - ck2*k', '0', '0', '0', '0'),
        ('0', '0', 'ck1*l', 'ck2*k', '-ck1*l - ck2*k', 'c_hold + ck1*l**2 + ck2*k**2', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
    ),
    "stiffness": (
        ('kp1', '0', '-kp1', '0', '0', '0', '0', '0', '0', '0'),
        ('0', 'kp2', '0', '-kp2', '0', '0', '0', '0', '0', '0'),
        ('-kp1', '0', 'kk1 + kp1', '0', '-kk1', 'kk1*l', '0', '0', '0', '0'),
        ('0', '-kp2', '0', 'kk2 + kp2', '-kk2', 'k*kk2', '0', '0', '0', '0'),
        ('0', '0', '-kk1', '-kk2', 'kk1 + kk2', '-k*kk2 - kk1*l', '0', '0', '0', '0'),
        ('0', '0', 'kk1*l', 'k*kk2', '-k*kk2 - kk1*l', 'k**2*kk2 + k_hold + kk1*l**2', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
        ('0', '0', '0', '0', '0', '0', '0', '0', '0', '0'),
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
