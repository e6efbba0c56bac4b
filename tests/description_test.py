"""derive.description: a drop model's bad description (kinds, ends, gravity) is a one-line error."""

from __future__ import annotations

import pytest

from mrgear.analysis.cli import main


@pytest.mark.parametrize("edit,message", [
    (('kind = "tire"', 'kind = "tyre"'), "kind = 'tyre': must be one of"),
    (('bottom = "ground"', 'bottom = "z1"'), "a tire's bottom must be a runway [[input]]"),
    (('lift_on = "z1"', 'lift_on = "z9"'), "[gravity] unknown coordinate(s) ['z9']"),
    (('acceleration = "g"', 'acceleration = "gee"'), "[gravity] acceleration = 'gee' is not a declared parameter"),
    (('bottom = "z2"', 'bottom = "ground"'), "only a kind = \"tire\" element may end on a runway input"),
])
def test_bad_drop_model_descriptions_are_one_line_errors(tmp_path, capsys, edit, message):
    from mrgear.derive.description import MODELS_DIR

    text = (MODELS_DIR / "droprig.toml").read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["--generated", str(tmp_path / "gen"), "derive", str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear derive: error:") and message in err, err
    assert not (tmp_path / "gen").exists() or not any((tmp_path / "gen").iterdir())
