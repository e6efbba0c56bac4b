"""Load a generated model module (never the derivation itself).

``sim`` sees a model only through ``generated/<name>.py``; see
:mod:`derive.codegen` for how those are produced.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np

from mrgear import generated

from .errors import MrgearError


class ModelNotFoundError(MrgearError, LookupError):
    pass


class StaleModelError(MrgearError):
    """A generated module edited by hand, or matrices that cannot be evaluated at the given parameters."""


def load_generated(name: str) -> ModuleType:
    """The generated module of model ``name`` (see :mod:`generated` for where it is looked for)."""
    try:
        module = generated.load(name)
    except generated.EditedModuleError as err:
        raise StaleModelError(str(err)) from None
    if module is None:
        raise ModelNotFoundError(
            f"no generated model '{name}': run `mrgear derive` (or `mrgear derive FILE.toml` for a description "
            "of your own) first")
    return module


def is_drop_model(name: str) -> bool:
    """Whether model ``name`` has touchdown force elements (tires, struts) or gravity: a model for drops,
    read from its generated module alone (no matrices evaluated)."""
    module = load_generated(name)
    return module.GRAVITY is not None or any(k != "mr_damper" for k in module.FORCE_KINDS)


@dataclass(frozen=True)
class Roles:
    """What the analysis needs to know about a model's coordinates: which signals to show and rate.

    From the ``role`` of each coordinate in the model description (heave, pitch,
    roll, occupant, seat, unsprung, other; "other" when not given).  With no
    roles declared, every coordinate is "other" and so shown everywhere.  (The
    force elements' gears and ground inputs, and the inputs' positions and
    tracks, are fields of NumericModel.)
    """

    coordinates: tuple[str, ...]
    labels: tuple[str, ...]
    units: tuple[str, ...]
    roles: tuple[str, ...]

    def with_role(self, *roles: str) -> list[str]:
        return [c for c, r in zip(self.coordinates, self.roles) if r in roles]

    def role_of(self, role: str) -> str | None:
        """The first coordinate with ``role`` (e.g. the body's heave), or None."""
        found = self.with_role(role)
        return found[0] if found else None

    def label(self, coordinate: str) -> str:
        return self.labels[self.coordinates.index(coordinate)]

    def unit(self, coordinate: str) -> str:
        return self.units[self.coordinates.index(coordinate)]

    @property
    def body(self) -> list[str]:
        return self.with_role("heave", "pitch", "roll")

    @property
    def shown(self) -> list[str]:
        """Coordinates in ride figures and metrics: all but the unsprung masses (all if that leaves none)."""
        return [c for c, r in zip(self.coordinates, self.roles) if r != "unsprung"] or list(self.coordinates)

    @property
    def fitness(self) -> list[str]:
        """Accelerations a tuning fitness and the LQR design weigh: body and occupants (else every shown coordinate)."""
        return self.with_role("heave", "pitch", "roll", "occupant") or self.shown

    @property
    def comfort(self) -> list[str]:
        """Vertical accelerations rated by ISO 2631-1 Wk: occupants and seats, else the body's heave."""
        return self.with_role("occupant", "seat") or self.with_role("heave")


@dataclass(frozen=True)
class NumericModel:
    """The numeric matrices of a model for one parameter set.

    ``M qdd + C qd + K q = B_F F + B_g xg + B_gd xg' + B_h r + B_hd r' + Q0`` (``r``: the
    reference attitude of an attitude hold, no columns without one); outputs
    ``points = P q``, ``strokes = S q + S_g xg``, force element top points ``A q``.
    ``Q0`` (gravity and lift) and ``S_g`` (a tire's ground) are zero in ride models.
    The energies are ``T = qd^T M qd / 2``, ``V = q^T K q / 2 - q^T B_g xg + xg^T K_gg xg / 2``
    and ``D = qd^T C qd / 2 - qd^T B_gd xg' + xg'^T C_gg xg' / 2``.
    """

    name: str
    coordinates: tuple[str, ...]
    coordinate_labels: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    inputs: tuple[str, ...]
    points: tuple[str, ...]
    forces: tuple[str, ...]
    force_labels: tuple[str, ...]
    coordinate_roles: tuple[str, ...]
    force_gears: tuple[str, ...]
    force_inputs: tuple[str | None, ...]
    input_labels: tuple[str, ...]
    input_tracks: tuple[str, ...]
    input_positions: np.ndarray  # m, forward
    source_sha256: str
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B_F: np.ndarray
    B_g: np.ndarray
    B_gd: np.ndarray
    P: np.ndarray
    S: np.ndarray
    A_top: np.ndarray
    Q0: np.ndarray
    S_g: np.ndarray
    force_kinds: tuple[str, ...]
    K_gg: np.ndarray  # (inputs x inputs) the springs' ground-ground block (energy only)
    C_gg: np.ndarray  # (inputs x inputs) the dampers' ground-ground block (energy only)
    Q_gravity: np.ndarray  # (n,) gravity's part of Q0, N or N m
    Q_lift: np.ndarray     # (n,) the lift's part of Q0 per unit lift factor: Q0 = Q_gravity + L Q_lift
    lift_factor: float     # L of the parameter values (0 without lift)
    gravity_on: tuple[str, ...] = ()  # the coordinates that carry weight ([gravity] on; none without gravity)
    gravity_g: float = 0.0            # m/s^2 (0 without gravity)
    hold_on: str | None = None        # the rotation an attitude hold acts on ([attitude_hold]; None: no hold)
    B_h: np.ndarray | None = None     # (n x held) held reference attitude -> generalized forces (held = 0 or 1)
    B_hd: np.ndarray | None = None    # (n x held) its rate -> generalized forces
    K_hh: np.ndarray | None = None    # (held x held) the hold spring's reference block (energy only)
    C_hh: np.ndarray | None = None    # (held x held) the hold damper's reference block (energy only)

    @property
    def held(self) -> int:
        """How many held references the model has (1 with an attitude hold, else 0)."""
        return 0 if self.hold_on is None else 1

    @property
    def n(self) -> int:
        return len(self.coordinates)

    def index(self, coordinate: str) -> int:
        return self.coordinates.index(coordinate)

    @property
    def roles(self) -> Roles:
        return Roles(self.coordinates, self.coordinate_labels, self.coordinate_units, self.coordinate_roles)

    @property
    def weight(self) -> float:
        """N: the weight of everything gravity acts on (0 without gravity)."""
        mass = np.diag(self.M)
        return self.gravity_g * float(sum(mass[self.index(c)] for c in self.gravity_on))

    def of_kind(self, *kinds: str) -> list[int]:
        """Indices of the force elements of these kinds."""
        return [i for i, k in enumerate(self.force_kinds) if k in kinds]

    @property
    def has_touchdown_elements(self) -> bool:
        """Whether any force element is a tire or a strut (nonlinear at rest: the linear views linearise)."""
        return any(k in ("tire", "oleo", "mr_strut") for k in self.force_kinds)


def numeric_model(name: str, values: dict[str, float]) -> NumericModel:
    """Evaluate the generated matrices of model ``name`` at ``values``."""
    mod = load_generated(name)
    try:
        m = mod.matrices(values)
    except (ValueError, ArithmeticError) as err:  # math.sqrt of a negative, a division by zero, an overflow
        raise StaleModelError(f"model '{name}': its matrices cannot be evaluated at these parameter values "
                              f"({type(err).__name__}: {err}); check the expressions of its points and positions "
                              "against the parameters") from None
    bad = [key for key, matrix in m.items() if not np.all(np.isfinite(matrix))]
    if bad:
        raise StaleModelError(f"model '{name}': the {bad[0]} matrix is not finite at these parameter values (a "
                              "parameter too large for its expressions, e.g. a square beyond 1e308)")
    lift = mod.GRAVITY["lift_factor"] if mod.GRAVITY else None
    if lift is None:
        q_gravity, q_lift, factor = m["constant_force"][:, 0], np.zeros(len(mod.COORDINATES)), 0.0
    else:
        q_gravity = mod.constant_force_matrix(dict(values) | {lift: 0.0})[:, 0]
        q_lift = mod.constant_force_matrix(dict(values) | {lift: 1.0})[:, 0] - q_gravity
        factor = float(values[lift])
    return NumericModel(
        name=name,
        coordinates=mod.COORDINATES,
        coordinate_labels=mod.COORDINATE_LABELS,
        coordinate_units=mod.COORDINATE_UNITS,
        inputs=mod.INPUTS,
        points=mod.POINTS,
        forces=mod.FORCES,
        force_labels=mod.FORCE_LABELS,
        coordinate_roles=mod.COORDINATE_ROLES,
        force_gears=mod.FORCE_GEARS,
        force_inputs=mod.FORCE_INPUTS,
        input_labels=mod.INPUT_LABELS,
        input_tracks=mod.INPUT_TRACKS,
        input_positions=m["input_position"][:, 0],
        source_sha256=mod.SOURCE_SHA256,
        M=m["mass"], C=m["damping"], K=m["stiffness"], B_F=m["force_input"],
        B_g=m["ground_displacement_input"], B_gd=m["ground_velocity_input"],
        P=m["point_displacement"], S=m["stroke"], A_top=m["top_point"],
        Q0=m["constant_force"][:, 0], S_g=m["stroke_ground"], force_kinds=mod.FORCE_KINDS,
        K_gg=m["ground_stiffness"], C_gg=m["ground_damping"],
        Q_gravity=q_gravity, Q_lift=q_lift, lift_factor=factor,
        gravity_on=tuple(mod.GRAVITY["on"]) if mod.GRAVITY else (),
        gravity_g=float(values[mod.GRAVITY["acceleration"]]) if mod.GRAVITY else 0.0,
        hold_on=mod.ATTITUDE_HOLD["on"] if mod.ATTITUDE_HOLD else None,
        B_h=m["hold_input"], B_hd=m["hold_rate_input"], K_hh=m["hold_stiffness"], C_hh=m["hold_damping"],
    )
