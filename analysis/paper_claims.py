"""The paper's claims beside our numbers: ``analysis/paper/claims.toml`` checked by :mod:`analysis.claims`.

Only :func:`analysis.compare.run` calls this, and only where the study of
analysis/paper/aircraft10.toml applies to the model (analysis.paper_data).  The
claims, their signals and thresholds are data; the one test the claims
vocabulary cannot say (the fuzzy law's voltage at rest, computed by the law's own
exact inference) is the named check below.
"""

from __future__ import annotations

from mrgear.sim.controllers import fuzzy as fz
from mrgear.sim.simulate import SimulationResult

from .claims import Claim, claims_table, evaluate, load_claims
from .paper_data import PAPER_DIR

CLAIMS_FILE = PAPER_DIR / "claims.toml"


def _fuzzy_rest_voltage(claim: Claim, results: dict[str, SimulationResult]) -> tuple[float, bool]:
    """The first commanded voltage equals the fuzzy inference at zero inputs (5/9 V, paper.md §5.4)."""
    v0 = float(fz.exact_voltage(0.0, 0.0))
    first = results[claim.fields["controller"]][claim.fields["records"][0]][0]
    return v0, abs(first - v0) < claim.fields["tolerance"]


#: The named checks of claims.toml (test = "check").
CHECKS = {"fuzzy_rest_voltage": _fuzzy_rest_voltage}


def findings(results: dict[str, SimulationResult], rows: list[tuple], controllers: dict) -> tuple[str, list[dict]]:
    """Our numbers beside each claim of the paper's section 4 and conclusions (``rows``: compare.metrics_rows).

    Returns the Markdown (a count line and the table) and the claims as dicts (claim, ours, agree).
    """
    claims = evaluate(load_claims(CLAIMS_FILE), results, rows, controllers, CHECKS)
    return claims_table(claims, "the paper's"), claims
