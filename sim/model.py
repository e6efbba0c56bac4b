"""Load a generated model module (never the derivation itself).

``sim`` sees a model only through ``generated/<name>.py``; see
:mod:`derive.codegen` for how those are produced.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from .errors import MrgearError


class ModelNotFoundError(MrgearError, LookupError):
    pass


def load_generated(name: str) -> ModuleType:
    """Import ``generated.<name>``, with a clear message if it does not exist."""
    try:
        return importlib.import_module(f"generated.{name}")
    except ModuleNotFoundError:
        raise ModelNotFoundError(
            f"no generated model '{name}': run `mrgear derive` (or `make derive`) first"
        ) from None


@dataclass(frozen=True)
class NumericModel:
    """The numeric matrices of a model for one parameter set.

    ``M qdd + C qd + K q = B_F F + B_g xg + B_gd xg'``; outputs
    ``points = P q``, ``strokes = S q``, damper top points ``A q``.
    """

    name: str
    coordinates: tuple[str, ...]
    coordinate_labels: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    inputs: tuple[str, ...]
    points: tuple[str, ...]
    forces: tuple[str, ...]
    force_labels: tuple[str, ...]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B_F: np.ndarray
    B_g: np.ndarray
    B_gd: np.ndarray
    P: np.ndarray
    S: np.ndarray
    A_top: np.ndarray

    @property
    def n(self) -> int:
        return len(self.coordinates)

    def index(self, coordinate: str) -> int:
        return self.coordinates.index(coordinate)


def numeric_model(name: str, values: dict[str, float]) -> NumericModel:
    """Evaluate the generated matrices of model ``name`` at ``values``."""
    mod = load_generated(name)
    m = mod.matrices(values)
    return NumericModel(
        name=name,
        coordinates=mod.COORDINATES,
        coordinate_labels=mod.COORDINATE_LABELS,
        coordinate_units=mod.COORDINATE_UNITS,
        inputs=mod.INPUTS,
        points=mod.POINTS,
        forces=mod.FORCES,
        force_labels=mod.FORCE_LABELS,
        M=m["mass"], C=m["damping"], K=m["stiffness"], B_F=m["force_input"],
        B_g=m["ground_displacement_input"], B_gd=m["ground_velocity_input"],
        P=m["point_displacement"], S=m["stroke"], A_top=m["top_point"],
    )
