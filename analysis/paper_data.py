"""The paper's study (analysis/paper/): printed values, figure numbering, and which model it fits.

The folder holds everything of the paper: the study file (``aircraft10.toml``),
its claims as data (``claims.toml``, checked by analysis.claims), its line
styles (``line_styles.toml``, read by analysis.plotting), the report's
introduction (``report_intro.md``), the errata and the project's account of it.

A study file names the model it belongs to and that model's coordinates, force
elements and runway inputs.  :func:`study_for` returns the study only while a
model matches all of them, so the published-frequency comparison, the claims
table and the paper's figure numbers follow the model they were written for,
and an edited copy of it gets the generic outputs instead.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from mrgear.sim.errors import MrgearError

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


@dataclass(frozen=True)
class Study:
    """One paper's study of one model: its printed matrices and its figure numbering."""

    name: str
    model: str
    scenario: str  # the scenario its claims are about
    printed: PrintedModel
    figures: dict[str, tuple[str, str]]  # key -> (file stem, title)
    notes: dict[str, str] = field(default_factory=dict)  # key -> the paper's words for an output

    def figure(self, key: str, stem: str, title: str) -> tuple[str, str]:
        """The paper's (stem, title) for figure ``key``, or the generic ones given."""
        return self.figures.get(key, (stem, title))


def real_matrix(rows, names: list[str]) -> sp.Matrix:
    """A matrix of expression strings in ``names`` (real symbols, as the derivation's are).

    Read by the same whitelist as model descriptions (derive.expressions): a study file is data.
    """
    from mrgear.derive.expressions import parse

    symbols = {n: sp.Symbol(n, real=True) for n in names}
    return sp.Matrix([[parse(cell, symbols) for cell in row] for row in rows])


def _parameter_names(model: str) -> list[str]:
    from mrgear.sim.model import load_generated

    return [name for name, *_ in load_generated(model).PARAMETERS]


def _study(path: Path, raw: dict) -> Study:
    printed = PrintedModel(
        published_frequencies=np.array(raw["published_natural_frequencies_rad_s"]),
        mass_diagonal=raw["printed_mass_diagonal"],
        stiffness=real_matrix(raw["printed_stiffness"], _parameter_names(raw["model"])),
        equation_of_row=raw["equation_of_row"],
    )
    figures = {k: (v[0], v[1]) for k, v in raw.get("figures", {}).items()}
    notes = {k: str(v) for k, v in raw.get("notes", {}).items()}
    return Study(path.stem, raw["model"], raw.get("scenario", ""), printed, figures, notes)


def study_for(model) -> Study | None:
    """The study whose model ``model`` (a sim.model.NumericModel) is, structure included; else None."""
    for path in sorted(PAPER_DIR.glob("*.toml")):
        raw = tomllib.loads(path.read_text())
        if "coordinates" not in raw:
            continue  # not a study file (claims.toml, line_styles.toml)
        fits = (raw.get("model") == model.name and tuple(raw.get("coordinates", ())) == tuple(model.coordinates)
                and tuple(raw.get("forces", ())) == tuple(model.forces)
                and tuple(raw.get("inputs", ())) == tuple(model.inputs))
        if fits:
            return _study(path, raw)
    return None


def generic_figure(study: Study | None, key: str, stem: str, title: str) -> tuple[str, str]:
    """(file stem, title) of a figure: the paper's numbering where a study applies, else the generic names."""
    return study.figure(key, stem, title) if study is not None else (stem, title)


def load_printed(study: str = "aircraft10") -> PrintedModel:
    """The printed matrices of study file ``analysis/paper/<study>.toml``."""
    path = PAPER_DIR / f"{study}.toml"
    return _study(path, tomllib.loads(path.read_text())).printed


#: The reproduction recipe's file name in PAPER_DIR: the steps of `mrgear reproduce`, their order and settings,
#: and the paper's sections
RECIPE = "recipe.toml"


@dataclass(frozen=True)
class RecipeStep:
    """One step of the recipe: an mrgear command into ``results/<out>``, with its settings for this run."""

    command: str
    out: str
    paper_section: bool
    settings: dict


def load_recipe(quick: bool = False, path: Path | None = None) -> tuple[str, list[RecipeStep]]:
    """(the paper's model, the steps) of the recipe, each with its ``quick`` or ``full`` settings."""
    import tomllib

    path = PAPER_DIR / RECIPE if path is None else path
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        steps = [RecipeStep(str(s["command"]), str(s["out"]), bool(s.get("paper_section", False)),
                            dict(s.get("quick" if quick else "full", {}))) for s in raw["step"]]
        return str(raw["recipe"]["model"]), steps
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise MrgearError(f"{path}: the reproduction recipe is unreadable ({err})") from None


def paper_sections(path: Path | None = None) -> tuple[str, ...]:
    """The commands of the paper's own sections, in the recipe's order (() without a recipe: the paper hidden)."""
    path = PAPER_DIR / RECIPE if path is None else path
    if not path.is_file():
        return ()
    return tuple(s.command for s in load_recipe(path=path)[1] if s.paper_section)
