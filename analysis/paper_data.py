"""The paper's printed values (analysis/paper/<model>.toml) as numbers and symbols."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy as sp

PAPER_DIR = Path(__file__).parent / "paper"


@dataclass(frozen=True)
class PrintedModel:
    published_frequencies: np.ndarray  # rad/s, in the paper's order
    mass_diagonal: list[str]
    stiffness: sp.Matrix               # symbolic, as printed
    equation_of_row: list[str]

    def numeric_stiffness(self, values: dict[str, float]) -> np.ndarray:
        subs = {sp.Symbol(k, real=True): v for k, v in values.items()}
        return np.array(self.stiffness.subs(subs).evalf(), dtype=float)

    def numeric_mass(self, values: dict[str, float]) -> np.ndarray:
        return np.diag([values[name] for name in self.mass_diagonal])


def real_matrix(rows) -> sp.Matrix:
    """A matrix of SymPy expression strings, every symbol real (as the derivation's are)."""
    def real(text: str) -> sp.Expr:
        expr = sp.sympify(text)
        return expr.xreplace({s: sp.Symbol(s.name, real=True) for s in expr.free_symbols})
    return sp.Matrix([[real(cell) for cell in row] for row in rows])


def load_printed(model: str = "aircraft10") -> PrintedModel:
    raw = tomllib.loads((PAPER_DIR / f"{model}.toml").read_text())
    stiffness = real_matrix(raw["printed_stiffness"])
    return PrintedModel(
        published_frequencies=np.array(raw["published_natural_frequencies_rad_s"]),
        mass_diagonal=raw["printed_mass_diagonal"],
        stiffness=stiffness,
        equation_of_row=raw["equation_of_row"],
    )
