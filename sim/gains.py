"""Gains files: the per-force-element settings of each voltage law, as data.

A gains file (TOML; default ``<params file stem>.gains.toml`` beside the
parameter file, else ``params/<model>.gains.toml``) has one table per
law; per-force-element values sit in a sub-table named after the force
element, law-wide values in the law's table itself::

    [pid]
    derivative_tau = 0.002        # s
    [pid.front]
    Kp = 75000.0                  # N/m
    Ki = 0.0                      # N/(m s)
    Kd = 80.0                     # N s/m
    vmax = 0.76                   # V

Every law is optional; a law that has a section must name every MR
element of the model and nothing else.  Each law's keys are its registry
entry's schema (sim.controllers).  ``mrgear tune`` writes files of this
form and ``--gains FILE`` reads them back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from .controllers import SCHEMAS, controlled_forces
from .controllers.schema import LawGains, LawSchema
from .errors import MrgearError
from .parameters import PARAMS_DIR
from .tomlfile import read_toml_digest

__all__ = ["Gains", "GainsError", "LawGains", "LawSchema", "load_gains", "render_gains", "controlled_forces",
           "default_gains_files", "default_gains_file"]


class GainsError(MrgearError, ValueError):
    """A gains file is malformed; the message names file, law, force element and key."""


@dataclass(frozen=True)
class Gains:
    """Every law's settings in one file (``source``) for one model's force elements.

    ``sha256``: the hash of the file's bytes as they were read ("" without a file).
    """

    source: str
    forces: tuple[str, ...]
    laws: dict[str, LawGains] = field(default_factory=dict)
    sha256: str = ""
    #: read from no file: the default files looked for, none of which exists (sim.gains.default_gains_files)
    looked: tuple[str, ...] = ()

    def get(self, law: str) -> LawGains | None:
        return self.laws.get(law)


def default_gains_files(model: str, params_source: str | Path | None = None) -> tuple[Path, ...]:
    """Where a command looks for gains without ``--gains``, in order: ``<stem>.gains.toml`` beside the
    parameter file ``params_source`` (a user's model keeps its files together, as its landing conditions
    do), then the shipped ``params/<model>.gains.toml`` (the paper's Table 2 for aircraft10, also for a
    parameter file of the user's)."""
    shipped = PARAMS_DIR / f"{model}.gains.toml"
    if params_source is None:
        return (shipped,)
    beside = Path(params_source).with_name(f"{Path(params_source).stem}.gains.toml")
    return (beside,) if beside.resolve() == shipped.resolve() else (beside, shipped)


def default_gains_file(model: str, params_source: str | Path | None = None) -> Path | None:
    """The first of :func:`default_gains_files` that exists, or None."""
    return next((p for p in default_gains_files(model, params_source) if p.is_file()), None)


def _bounded(source: str, where: str, key: str, value, lower: float, upper: float | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise GainsError(f"{source}: [{where}] {key} = {value!r}: not a finite number")
    if value < lower or (upper is not None and value > upper):
        bound = f"in [{lower:g}, {upper:g}]" if upper is not None else f">= {lower:g}"
        raise GainsError(f"{source}: [{where}] {key} = {value!r}: must be {bound}")
    return float(value)


def _law(source: str, law: str, table: dict, forces: tuple[str, ...], coordinates: tuple[str, ...]) -> LawGains:
    schema = SCHEMAS[law]
    per_keys = {k for k, *_ in schema.per_force}
    wide = {k: b for k, *b in schema.law_wide}
    coord_tables = {k: b for k, *b in schema.per_coordinate}
    allowed = set(wide) | set(coord_tables) | (set(forces) if per_keys else set())
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise GainsError(f"{source}: [{law}] unknown key(s) {unknown}; allowed: {sorted(allowed)} "
                         f"(force elements of the model: {list(forces)})")
    per_force = {}
    if per_keys:
        missing = [f for f in forces if f not in table]
        if missing:
            raise GainsError(f"{source}: [{law}] missing force element(s) {missing}: give [{law}.{missing[0]}] "
                             f"with {sorted(per_keys)}")
        for force in forces:
            where = f"{law}.{force}"
            entry = table[force]
            if not isinstance(entry, dict):
                raise GainsError(f"{source}: [{law}] {force} must be a table [{where}]")
            bad = sorted(set(entry) ^ per_keys)
            if bad:
                raise GainsError(f"{source}: [{where}] needs exactly {sorted(per_keys)}; wrong or missing: {bad}")
            per_force[force] = {k: _bounded(source, where, k, entry[k], lo, hi) for k, lo, hi in schema.per_force}
    law_wide = {k: _bounded(source, law, k, table[k], lo, hi) for k, (lo, hi) in wide.items() if k in table}
    tables = {}
    for name, (lo, hi) in coord_tables.items():
        if name in table:
            entries = table[name]
            if not isinstance(entries, dict):
                raise GainsError(f"{source}: [{law}] {name} must be a table of coordinate = value")
            stray = sorted(set(entries) - set(coordinates))
            if stray:
                raise GainsError(f"{source}: [{law}.{name}] unknown coordinate(s) {stray}")
            tables[name] = {c: _bounded(source, f"{law}.{name}", c, v, lo, hi) for c, v in entries.items()}
            if name == "output_scales" and any(v == 0 for v in tables[name].values()):
                raise GainsError(f"{source}: [{law}.{name}] scales must be positive")
    return LawGains(law, per_force, law_wide, tables)


def load_gains(path: str | Path | None, model, params_source: str | Path | None = None) -> Gains:
    """Read and check a gains file for ``model`` (a sim.model.NumericModel).

    ``path`` None: the first of :func:`default_gains_files` (beside the parameter file
    ``params_source``, then ``params/<model>.gains.toml``) that exists, else no gains
    (every law with defaults still runs; PID asks for a file).
    """
    if path is None:
        found = default_gains_file(model.name, params_source)
        if found is None:
            looked = tuple(str(p) for p in default_gains_files(model.name, params_source))
            return Gains(f"{' or '.join(looked)} (none)", controlled_forces(model), looked=looked)
        path = found
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise GainsError(f"{source}: gains file not found")
    raw, sha256 = read_toml_digest(path, GainsError)
    unknown = sorted(set(raw) - set(SCHEMAS))
    if unknown:
        raise GainsError(f"{source}: unknown law(s) {unknown}; known: {sorted(SCHEMAS)}")
    laws = {}
    for law, table in raw.items():
        if not isinstance(table, dict):
            raise GainsError(f"{source}: {law} must be a table [{law}]")
        laws[law] = _law(source, law, table, controlled_forces(model), tuple(model.coordinates))
    return Gains(source, controlled_forces(model), laws, sha256)


def render_gains(law: LawGains, forces: tuple[str, ...], header: str = "") -> str:
    """TOML text of one law's settings, readable by :func:`load_gains`."""
    lines = [f"# {line}" for line in header.splitlines()] + ([""] if header else [])
    lines.append(f"[{_key(law.law)}]")
    lines += [f"{k} = {float(v)!r}" for k, v in law.law_wide.items()]
    for name, table in law.tables.items():
        lines += ["", f"[{_key(law.law)}.{name}]"] + [f"{c} = {float(v)!r}" for c, v in table.items()]
    for force in forces:
        if force in law.per_force:
            lines += ["", f"[{_key(law.law)}.{force}]"] + [f"{k} = {float(v)!r}" for k, v in law.per_force[force].items()]
    return "\n".join(lines) + "\n"


def _key(law: str) -> str:
    return f'"{law}"' if "-" in law else law
