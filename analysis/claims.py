"""Claims as data: a TOML file of statements about a comparison's numbers, checked by one small vocabulary.

A claims file (the paper's is ``analysis/paper/claims.toml``, whose header
documents every test and field) holds a ``[signals]`` table (a claim's names of
signals -> the model's coordinates), a ``baseline`` law and ``[[claim]]`` tables.
Each claim names a ``test`` of the vocabulary below, the law(s), signals or
records it reads, its threshold and an ``ours`` template for the table.  A test
the vocabulary cannot say is a named Python check the caller passes in.

Tests: ``change_below``, ``change_not_below``, ``largest_change_below`` (on the
RMS change vs the baseline, in %, of :func:`analysis.compare.metrics_rows`);
``peak_near``, ``range_within``, ``levels`` (on a law's recorded signals);
``lower_change_count`` (two laws' changes); ``check`` (a named check).

Examples
--------
>>> from mrgear.analysis.claims import ClaimSet, Claim, evaluate
>>> rows = [("passive", "x", "bounce", "displacement", 1.0, 2.0, float("nan")),
...         ("soft", "x", "bounce", "displacement", 0.5, 1.0, -50.0)]
>>> claims = ClaimSet("passive", {"bounce": "x"}, (Claim("Soft reduces bounce", "change_below",
...     {"controller": "soft", "signals": ["bounce"], "quantities": ["displacement"], "threshold": 0.0,
...      "ours": "RMS {displacement}"}),))
>>> evaluate(claims, {"passive": None, "soft": None}, rows, {})
[{'claim': 'Soft reduces bounce', 'ours': 'RMS -50.0 %', 'agree': 'yes'}]
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from mrgear.sim.errors import MrgearError

from .output import markdown_table

#: test -> the fields a claim of that test must give (beside ``statement``, ``test`` and ``ours``)
FIELDS = {
    "change_below": ("controller", "signals", "quantities", "threshold"),
    "change_not_below": ("controller", "signals", "quantities", "threshold"),
    "largest_change_below": ("controller", "signals", "quantities", "threshold"),
    "peak_near": ("controller", "records", "paper", "tolerance"),
    "range_within": ("controller", "records", "threshold"),
    "levels": ("controller", "records", "labels", "attribute", "fractions", "unit"),
    "lower_change_count": ("controller", "than", "quantities", "more_than"),
    "check": ("check", "controller"),
}


class ClaimsFileError(MrgearError):
    """A claims file is malformed: named with the file, the claim's number and the key."""


@dataclass(frozen=True)
class Claim:
    """One statement and how its truth is read from the numbers.

    ``fields`` holds the test's keys of :data:`FIELDS` and the ``ours`` template.
    """

    statement: str
    test: str
    fields: dict

    def laws(self) -> set[str]:
        """The laws (controller names) the claim reads."""
        return {self.fields["controller"]} | ({self.fields["than"]} if "than" in self.fields else set())


@dataclass(frozen=True)
class ClaimSet:
    """A claims file: the baseline law, the claims' signal names -> model coordinates, and the claims in order."""

    baseline: str
    signals: dict[str, str]
    claims: tuple[Claim, ...]


def load_claims(path: str | Path) -> ClaimSet:
    """Read and check a claims file (data only: every key is checked, nothing is executed).

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    ClaimSet

    Raises
    ------
    ClaimsFileError
        An unknown test, a missing field, a wrong type; named with the file and the claim's number.
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise ClaimsFileError(f"{path}: cannot read the claims file: {' '.join(str(err).split())}") from None
    signals = raw.get("signals", {})
    if not isinstance(signals, dict) or not all(isinstance(v, str) for v in signals.values()):
        raise ClaimsFileError(f"{path}: [signals] must map names to coordinate names (strings)")
    claims = []
    for i, c in enumerate(raw.get("claim", []), 1):
        test = c.get("test")
        if test not in FIELDS:
            raise ClaimsFileError(f"{path}: claim {i}: test = {test!r}: unknown (known: {', '.join(FIELDS)})")
        for key in ("statement", "ours", *FIELDS[test]):
            if key not in c:
                raise ClaimsFileError(f"{path}: claim {i} ({test}): missing key '{key}'")
        unknown = set(c.get("signals", ())) - set(signals)
        if unknown:
            raise ClaimsFileError(f"{path}: claim {i}: signals {sorted(unknown)} are not in [signals]")
        fields = {k: v for k, v in c.items() if k not in ("statement", "test")}
        claims.append(Claim(str(c["statement"]), test, fields))
    return ClaimSet(str(raw.get("baseline", "passive")), dict(signals), tuple(claims))


def _pct(value: float) -> str:
    return f"{value:+.1f} %"


def _span(results, law: str, records: list[str]) -> tuple[float, float]:
    r = results[law]
    return min(float(r[k].min()) for k in records), max(float(r[k].max()) for k in records)


def _evaluate_one(claim: Claim, claims: ClaimSet, change, results, controllers, checks) -> tuple[str, bool]:
    """(ours, agrees) of one claim."""
    f, law = claim.fields, claim.fields["controller"]
    pairs = [(s, q) for s in f.get("signals", claims.signals) for q in f["quantities"]] if "quantities" in f else []
    got = {pair: change.get((law, *pair), np.nan) for pair in pairs}
    if claim.test in ("change_below", "change_not_below"):
        below = all(v < f["threshold"] for v in got.values())
        return f["ours"].format(**{q: _pct(v) for (_, q), v in got.items()}), below == (claim.test == "change_below")
    if claim.test == "largest_change_below":
        worst = max(abs(v) for v in got.values())
        return f["ours"].format(value=worst), worst < f["threshold"]
    if claim.test == "peak_near":
        peak = _span(results, law, f["records"])[1]
        return f["ours"].format(value=peak), abs(peak - f["paper"]) < f["tolerance"]
    if claim.test == "range_within":
        lo, hi = _span(results, law, f["records"])
        return f["ours"].format(lo=lo, hi=hi), max(abs(lo), abs(hi)) <= f["threshold"]
    if claim.test == "levels":
        scale = np.broadcast_to(getattr(controllers[law], f["attribute"]), len(f["records"]))
        levels = [set(np.unique(results[law][k])) for k in f["records"]]
        text = "; ".join(f"{label}: " + ", ".join(f"{v:g}" for v in sorted(vs)) + f" {f['unit']}"
                         for label, vs in zip(f["labels"], levels))
        ok = all(vs <= {x * s for x in f["fractions"]} for vs, s in zip(levels, scale))
        return f["ours"].format(levels=text), ok
    if claim.test == "lower_change_count":
        count = sum(v < change.get((f["than"], *pair), np.nan) for pair, v in got.items())
        return f["ours"].format(count=count, total=len(pairs)), count > f["more_than"]
    if f["check"] not in checks:
        raise ClaimsFileError(f"claim {claim.statement!r}: check = {f['check']!r}: no such check "
                              f"(known: {', '.join(checks) or 'none'})")
    value, ok = checks[f["check"]](claim, results)
    return f["ours"].format(value=value), ok


def evaluate(claims: ClaimSet, results: dict, rows: list[tuple], controllers: dict,
             checks: dict[str, Callable] | None = None) -> list[dict]:
    """Each claim whose laws (and the baseline) were run, with our numbers and whether it holds.

    Parameters
    ----------
    claims : ClaimSet
    results : dict
        Law name -> its simulation result (records by name: ``result["force_front"]``).
    rows : list of tuple
        :func:`analysis.compare.metrics_rows`: (law, coordinate, label, quantity, rms, peak, change [%], ...).
    controllers : dict
        Law name -> its controller (the ``levels`` test reads an attribute of it).
    checks : dict, optional
        Check name -> ``check(claim, results) -> (value, holds)`` for the claims of test ``check``.

    Returns
    -------
    list of dict
        ``{"claim": statement, "ours": text, "agree": "yes" | "no"}`` in the file's order.
    """
    names = {coord: name for name, coord in claims.signals.items()}
    change = {(law, names[coord], q): ch for law, coord, _, q, _, _, ch, *_ in rows if coord in names}
    out = []
    for claim in claims.claims:
        if not claim.laws() | {claims.baseline} <= set(results):
            continue
        ours, ok = _evaluate_one(claim, claims, change, results, controllers, checks or {})
        out.append({"claim": claim.statement, "ours": ours, "agree": "yes" if ok else "no"})
    return out


def claims_table(evaluated: list[dict], whose: str = "the") -> str:
    """The evaluated claims as Markdown: a count line ("N of M of <whose> claims hold ..."), then the table."""
    agree = sum(c["agree"] == "yes" for c in evaluated)
    header = f"{whose.removeprefix('the ')} claim" if whose != "the" else "claim"
    return (f"{agree} of {len(evaluated)} of {whose} claims hold in our simulation.\n\n"
            + markdown_table([header, "ours", "agrees"], [(c["claim"], c["ours"], c["agree"]) for c in evaluated]))
