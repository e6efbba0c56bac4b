"""Without the paper's folder (analysis/paper/) every command runs on a model that is not the paper's, and nothing
it writes or prints mentions the paper: the paper is data in one folder, the code is generic."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mrgear.analysis import paper_data
from mrgear.analysis.cli import main
from mrgear.sim.road import SCENARIOS_DIR

#: what would betray the paper: its name, a figure, table or equation number of it
PAPER_WORDS = re.compile(r"(?i)paper|\bfig(ure)?s?\.? ?\d|\btable \d|\beqs?\.? ?\(\d")


@pytest.fixture
def no_paper(tmp_path, monkeypatch):
    """The paper's folder hidden: an empty directory where analysis/paper/ was."""
    empty = tmp_path / "no_paper"
    empty.mkdir()
    monkeypatch.setattr(paper_data, "PAPER_DIR", empty)
    return empty


def _texts(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): p.read_text(encoding="utf-8") for p in root.rglob("*")
            if p.suffix in (".md", ".csv", ".json", ".toml", ".txt")}


@pytest.mark.slow  # seven commands (about 30 s with a warm cache)
def test_every_command_runs_on_a_non_paper_model_without_the_paper_folder(no_paper, tmp_path, capsys):
    assert not list(no_paper.iterdir())
    bump = str(SCENARIOS_DIR / "bump.toml")
    model = ["--model", "quarter_car"]
    out = tmp_path / "results"
    runs = [
        ["modal", *model],
        ["hysteresis", *model, "--cycles", "1"],
        ["simulate", *model, "--scenario", bump],
        ["compare", *model, "--scenario", bump],
        ["tune", *model, "--scenario", bump, "--particles", "2", "--iterations", "1"],
        ["freq", *model, "--points", "2"],
    ]
    for argv in runs:
        assert main([*argv, "--out", str(out / argv[0])]) == 0, argv
    assert main(["report", "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert not PAPER_WORDS.search(printed.out + printed.err), PAPER_WORDS.findall(printed.out + printed.err)
    texts = _texts(out)
    assert {"REPORT.md", "compare/compare.md", "modal/modal.md"} <= set(texts), sorted(texts)
    found = {name: PAPER_WORDS.findall(text) for name, text in texts.items() if PAPER_WORDS.search(text)}
    assert not found, found
    figures = [p.name for p in out.rglob("*.png")]
    assert figures and not [f for f in figures if PAPER_WORDS.search(f)]


def test_without_the_paper_folder_no_study_applies_and_styles_are_generic(no_paper, model):
    """The paper's own model, with its folder hidden, is a model like any other."""
    from mrgear.analysis.plotting import style_for
    from mrgear.analysis.report import paper_intro

    assert paper_data.study_for(model) is None
    assert paper_intro() is None
    assert style_for("passive", 0)["linestyle"] == "-."
