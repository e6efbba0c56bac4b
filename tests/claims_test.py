"""analysis.claims: the claims vocabulary on hand-made numbers, the paper's claims file, malformed files."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from mrgear.analysis.claims import Claim, ClaimSet, ClaimsFileError, claims_table, evaluate, load_claims
from mrgear.analysis.paper_claims import CHECKS, CLAIMS_FILE

NAN = float("nan")


def _rows(changes: dict[tuple[str, str, str], float]) -> list[tuple]:
    """compare.metrics_rows-shaped rows: (law, coordinate, label, quantity, rms, peak, change %)."""
    return [(law, coord, coord, q, 1.0, 1.0, ch) for (law, coord, q), ch in changes.items()]


def _claim(test: str, **fields) -> Claim:
    return Claim(f"a {test} claim", test, fields)


def _one(claim: Claim, results, rows, controllers=None) -> dict:
    (got,) = evaluate(ClaimSet("base", {"up": "x", "down": "y"}, (claim,)), results, rows, controllers or {})
    return got


RESULTS = {"base": {}, "a": {"f1": np.array([-2.0, 3.0]), "f2": np.array([-4.0, 1.0]),
                             "v1": np.array([0.0, 0.5, 1.0]), "v2": np.array([0.0, 2.0])}, "b": {}}
ROWS = _rows({("a", "x", "displacement"): -10.0, ("a", "x", "acceleration"): 4.0,
              ("a", "y", "displacement"): -3.0, ("a", "y", "acceleration"): -1.0,
              ("b", "x", "displacement"): -5.0, ("b", "x", "acceleration"): 9.0,
              ("b", "y", "displacement"): -4.0, ("b", "y", "acceleration"): 2.0})


@pytest.mark.parametrize("test,fields,ours,agree", [
    ("change_below", dict(signals=["up"], quantities=["displacement"], threshold=0.0, ours="RMS {displacement}"),
     "RMS -10.0 %", "yes"),
    ("change_below", dict(signals=["up"], quantities=["displacement", "acceleration"], threshold=0.0,
                          ours="{displacement}, {acceleration}"), "-10.0 %, +4.0 %", "no"),
    ("change_not_below", dict(signals=["up"], quantities=["displacement", "acceleration"], threshold=0.0,
                              ours="{displacement}, {acceleration}"), "-10.0 %, +4.0 %", "yes"),
    ("change_below", dict(signals=["up"], quantities=["displacement"], threshold=-10.0, ours="{displacement}"),
     "-10.0 %", "no"),  # strictly below
    ("largest_change_below", dict(signals=["up", "down"], quantities=["displacement", "acceleration"],
                                  threshold=10.5, ours="{value:.1f}"), "10.0", "yes"),
    ("peak_near", dict(records=["f1", "f2"], paper=3.2, tolerance=0.25, ours="{value:.3f}"), "3.000", "yes"),
    ("peak_near", dict(records=["f1", "f2"], paper=3.3, tolerance=0.25, ours="{value:.3f}"), "3.000", "no"),
    ("range_within", dict(records=["f1", "f2"], threshold=4.0, ours="[{lo:.0f}, {hi:.0f}]"), "[-4, 3]", "yes"),
    ("range_within", dict(records=["f1"], threshold=2.9, ours="[{lo:.0f}, {hi:.0f}]"), "[-2, 3]", "no"),
    ("lower_change_count", dict(than="b", quantities=["displacement", "acceleration"], more_than=2,
                                ours="{count} of {total}"), "3 of 4", "yes"),
    ("lower_change_count", dict(than="b", quantities=["displacement", "acceleration"], more_than=3,
                                ours="{count} of {total}"), "3 of 4", "no"),
])
def test_each_test_of_the_vocabulary(test, fields, ours, agree):
    got = _one(_claim(test, controller="a", **fields), RESULTS, ROWS)
    assert got == {"claim": f"a {test} claim", "ours": ours, "agree": agree}


def test_levels_are_fractions_of_the_laws_attribute_per_record():
    claim = _claim("levels", controller="a", records=["v1", "v2"], labels=["one", "two"], attribute="vmax",
                   fractions=[0.0, 0.5, 1.0], unit="V", ours="{levels}")
    law = SimpleNamespace(vmax=np.array([1.0, 4.0]))
    assert _one(claim, RESULTS, ROWS, {"a": law}) == {"claim": claim.statement, "agree": "yes",
                                                      "ours": "one: 0, 0.5, 1 V; two: 0, 2 V"}
    law = SimpleNamespace(vmax=1.0)  # broadcast: 2 V is not a level of 1 V
    assert _one(claim, RESULTS, ROWS, {"a": law})["agree"] == "no"


def test_a_claim_is_left_out_unless_its_laws_and_the_baseline_ran():
    claim = _claim("change_below", controller="a", signals=["up"], quantities=["displacement"], threshold=0.0,
                   ours="{displacement}")
    claims = ClaimSet("base", {"up": "x"}, (claim,))
    assert evaluate(claims, {"a": {}}, ROWS, {}) == []
    assert evaluate(claims, {"base": {}, "b": {}}, ROWS, {}) == []
    assert len(evaluate(claims, {"base": {}, "a": {}}, ROWS, {})) == 1


def test_a_missing_change_is_not_a_reduction():
    got = _one(_claim("change_below", controller="a", signals=["up"], quantities=["displacement"], threshold=0.0,
                      ours="{displacement}"), RESULTS, _rows({("a", "x", "displacement"): NAN}))
    assert got["agree"] == "no" and got["ours"] == "+nan %"


def test_the_papers_claims_file_holds_the_23_claims_of_paper_md():
    claims = load_claims(CLAIMS_FILE)
    assert len(claims.claims) == 23 and claims.baseline == "passive"
    assert claims.signals == {"bounce": "x", "pitch": "theta", "roll": "beta", "pilot1": "xp1", "pilot2": "xp2",
                              "seat1": "xk1", "seat2": "xk2"}
    named = {c.fields["check"] for c in claims.claims if c.test == "check"}
    assert named == set(CHECKS) == {"fuzzy_rest_voltage"}  # the one claim the vocabulary cannot say
    paper_md = (CLAIMS_FILE.parent / "paper.md").read_text()
    section = paper_md.split("## 8. The paper's claims")[1].split("\n## ")[0]
    numbered = [line for line in section.splitlines() if line.startswith("| ") and line.split("|")[1].strip().isdigit()]
    assert len(numbered) == len(claims.claims)


def test_the_table_counts_what_holds():
    text = claims_table([{"claim": "c1", "ours": "1", "agree": "yes"}, {"claim": "c2", "ours": "2", "agree": "no"}],
                        "the paper's")
    assert text.startswith("1 of 2 of the paper's claims hold in our simulation.\n\n| paper's claim | ours | agrees |")


@pytest.mark.parametrize("body,message", [
    ('[[claim]]\nstatement = "s"\ntest = "magic"\nours = ""\n', "claim 1: test = 'magic': unknown"),
    ('[[claim]]\nstatement = "s"\ntest = "range_within"\ncontroller = "a"\nrecords = ["f"]\nours = ""\n',
     "claim 1 (range_within): missing key 'threshold'"),
    ('[signals]\nup = "x"\n[[claim]]\nstatement = "s"\ntest = "change_below"\ncontroller = "a"\nsignals = ["side"]\n'
     'quantities = ["displacement"]\nthreshold = 0.0\nours = ""\n', "signals ['side'] are not in [signals]"),
    ("[[claim]\n", "cannot read the claims file"),
    ("[signals]\nup = 1\n", "[signals] must map names"),
])
def test_a_malformed_claims_file_is_one_line_naming_the_claim(tmp_path, body, message):
    path = tmp_path / "claims.toml"
    path.write_text(body)
    with pytest.raises(ClaimsFileError) as err:
        load_claims(path)
    assert str(err.value).startswith(str(path)) and message in str(err.value) and "\n" not in str(err.value)
