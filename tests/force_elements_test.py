"""sim.force_elements: an element's bad parameters (strut, tire) are one-line errors."""

from __future__ import annotations

import pytest

from mrgear.analysis.cli import main


@pytest.mark.parametrize("edit,message", [
    (("gas_volume = 3.0e-3", "gas_volume = 1.0e-3"), "swept volume"),
    (("stiffness = 1.0e6", "stiffness = -1.0"), "[element.tire] stiffness"),
    (("polytropic_index = 1.1", "polytropic_index = 3.0"), "polytropic_index"),
    (("orifice_area = 3.0e-4", "orifce_area = 3.0e-4"), "missing key(s) ['orifice_area']"),
    (("[element.tire]", "[element.tyre]"), "missing table(s) ['element.tire']"),
    (("L = 1.0", "L = -1.0"), "ratio must not be negative"),
])
def test_bad_element_parameters_are_one_line_errors(tmp_path, capsys, edit, message):
    from mrgear.sim.parameters import PARAMS_DIR

    text = (PARAMS_DIR / "droprig.toml").read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["droptest", "--model", "droprig", "--params", str(bad), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear droptest: error:") and message in err and "\n" not in err
    assert not (tmp_path / "o").exists()
