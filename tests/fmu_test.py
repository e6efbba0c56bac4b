"""FMI 2.0 export (issues 12, 18, 19): what the FMU declares and how it is built.

Validators (FMPy's and fmu-manipulation-toolbox's), the model description (generator, event
indicators, units with base units, exact dependencies, source files, GUID), a rebuild from the
shipped sources, hostile strings from a user's files, a touchdown start, and the one-line errors.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

from mrgear.analysis import fmu as F  # noqa: E402
from mrgear.analysis.cli import main  # noqa: E402
from mrgear.analysis.fmu_check import fmpy_run, input_table, pointwise  # noqa: E402
from mrgear.analysis.fmu_units import base_unit, canonical  # noqa: E402
from mrgear.derive.description import ModelDescriptionError  # noqa: E402
from mrgear.sim.errors import MrgearError  # noqa: E402
from mrgear.sim.parameters import PARAMS_DIR, load_parameters  # noqa: E402

from .fmu_support import ROOT, fmu, ride_run, scenario  # noqa: E402

pytestmark = pytest.mark.fmu

ALL = [("quarter_car", False), ("aircraft10", False), ("droprig", False), ("droprig_mr", False),
       ("aircraft10", True), ("droprig_mr", True)]


def _xml(path: Path) -> ET.Element:
    return ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))


@pytest.mark.parametrize("model,cosim", ALL)
def test_fmpy_finds_no_problem(model, cosim):
    assert validate_fmu(str(fmu(model, cosim))) == []


@pytest.mark.parametrize("model,cosim", ALL)
def test_fmu_manipulation_toolbox_finds_no_problem(model, cosim):
    tool = Path(sys.executable).parent / "fmutool"
    if not tool.is_file():
        pytest.skip("fmu-manipulation-toolbox is not installed (pip install 'mrgear[fmu-check]')")
    done = subprocess.run([str(tool), "-input", str(fmu(model, cosim)), "-check"], capture_output=True, text=True,
                          timeout=120)
    text = done.stdout + done.stderr
    assert "compliant with FMI-2.0" in text and "No semantic error" in text, text
    assert "ERROR" not in text and "WARNING" not in text, text


def test_model_description_names_generator_hash_and_sympy():
    import sympy

    from mrgear.sim.model import load_generated

    path = fmu("aircraft10")
    text = zipfile.ZipFile(path).read("modelDescription.xml").decode()
    assert 'generationTool="mrgear fmu' in text and f"SymPy {sympy.__version__}" in text
    assert load_generated("aircraft10").SOURCE_SHA256 in text
    names = zipfile.ZipFile(path).namelist()
    assert {"sources/model.h", "sources/mrgear_fmi2.c", "binaries/linux64/aircraft10.so"} <= set(names)
    md = fmpy.read_model_description(str(path))
    variables = {v.name: v for v in md.modelVariables}
    assert variables["M"].causality == "parameter" and float(variables["M"].start) == 22000.0
    assert variables["M"].unit == "kg"
    for name in ("ground_xg1", "ground_vel_xg3", "voltage_cmd_front"):
        assert variables[name].causality == "input"
    for name in ("x", "theta_vel", "xp1_acc", "stroke_front", "force_rear_left", "voltage_rear_right", "top_vel_front"):
        assert variables[name].causality == "output"
    # events: two per MR damper (the Bouc-Wen signs); directional derivatives; sources listed
    assert md.numberOfEventIndicators == 6 and md.modelExchange.providesDirectionalDerivative
    assert md.buildConfigurations[0].sourceFileSets[0].sourceFiles == ["mrgear_fmi2.c"]
    assert md.defaultExperiment.tolerance is not None and md.defaultExperiment.stepSize is not None


@pytest.mark.parametrize("model,events", [("quarter_car", 2), ("droprig", 5), ("droprig_mr", 6)])
def test_every_switch_has_an_event_indicator(model, events):
    """tire: contact and push; oleo: both stops and the flow direction; MR: both stops and the Bouc-Wen signs."""
    assert fmpy.read_model_description(str(fmu(model))).numberOfEventIndicators == events


@pytest.mark.parametrize("model,variant,sink,events", [
    ("aircraft10_oleo", False, 3.05, 3 * (3 + 11) + 3 * 2),  # each oleo: stops, flow, 11 pin points
    ("tm_x_3561", False, 1.524, 3 + 3),                       # the tire's loss factor: its rate
    ("droprig", True, 3.05, 3 + 2 + 1 + 3)])                  # loss factor, 3 interior table points
def test_every_switch_of_the_terms_has_an_event_indicator(model, variant, sink, events):
    """A loss factor: the tire's rate; a force table: each interior point; a metering pin: each point."""
    from .fmu_support import TIRE_TABLE_VARIANT, write_variant

    params = str(write_variant(model, *TIRE_TABLE_VARIANT)) if variant else None
    md = fmpy.read_model_description(str(fmu(model, params=params, sink=sink)))
    assert md.numberOfEventIndicators == events
    names = {v.name for v in md.modelVariables if v.causality == "parameter"}
    expected = {"aircraft10_oleo": {"element_front_metering_pin_stroke_10", "element_front_recoil_orifice_area",
                                    "element_rear_left_friction_force"},
                "tm_x_3561": {"element_tire_smiley_horne_vertical_force_coefficient", "element_tire_loss_factor",
                              "element_strut_hydraulic_area", "element_strut_atmospheric_pressure"},
                "droprig": {"element_tire_force_table_force_4", "element_tire_hysteresis_velocity"}}[model]
    assert expected <= names


# ------------------------------------------------------------------ units

@pytest.mark.parametrize("text,spelling,base", [
    ("N s/m", "N.s/m", {"kg": 1, "s": -1}), ("N.s/m", "N.s/m", {"kg": 1, "s": -1}),
    ("m/s/s", "m/s2", {"m": 1, "s": -2}), ("m/s^2", "m/s2", {"m": 1, "s": -2}), ("-", "1", {}), ("1", "1", {}),
    ("kg m^2", "kg.m2", {"kg": 1, "m": 2}), ("N.s/(m.V)", "N.s/(m.V)", {"m": -2, "s": 2, "A": 1}),
    ("rad/s2", "rad/s2", {"rad": 1, "s": -2}), ("kg/m3", "kg/m3", {"kg": 1, "m": -3}),
    ("Pa", "Pa", {"kg": 1, "m": -1, "s": -2}), ("1/m2", "1/m2", {"m": -2}), ("V", "V", {"kg": 1, "m": 2, "s": -3, "A": -1}),
])
def test_units_have_one_spelling_and_a_base_unit(text, spelling, base):
    assert canonical(text) == spelling
    assert base_unit(text) == (1.0, base)


def test_a_unit_that_does_not_parse_is_kept_without_a_base_unit():
    assert canonical("furlong/fortnight") is None and base_unit("m//s") is None
    assert base_unit("deg")[0] == pytest.approx(np.pi / 180)


@pytest.mark.parametrize("model", ["aircraft10", "droprig_mr"])
def test_every_unit_of_the_fmu_has_base_units_and_one_spelling(model):
    root = _xml(fmu(model))
    units = {u.get("name"): u for u in root.iter("Unit")}
    used = {r.get("unit") for r in root.iter("Real") if r.get("unit")}
    assert used <= set(units)
    for name, unit in units.items():
        assert canonical(name) == name, name
        assert unit.find("BaseUnit") is not None, name
    assert {"N.s/m", "m/s2", "1"} <= set(units) and not {"N s/m", "m/s^2", "-"} & set(units)


# ------------------------------------------------------------------ model structure

def _structure(path: Path):
    root = _xml(path)
    names = [sv.get("name") for sv in root.iter("ScalarVariable")]
    out = {}
    for section in ("Outputs", "Derivatives", "InitialUnknowns"):
        out[section] = {}
        for u in root.find("ModelStructure").find(section):
            deps = [names[int(i) - 1] for i in u.get("dependencies").split()]
            out[section][names[int(u.get("index")) - 1]] = dict(zip(deps, u.get("dependenciesKind").split()))
    return out


def test_voltage_commands_reach_no_output():
    """Item 3: a voltage law closed around the FMU is no algebraic loop."""
    s = _structure(fmu("aircraft10"))
    for name, deps in s["Outputs"].items():
        assert not any(k.startswith("voltage_cmd_") for k in deps), name
    assert s["Derivatives"]["der(voltage_front)"] == {"voltage_front": "fixed", "voltage_cmd_front": "fixed"}
    assert s["Derivatives"]["der(x)"] == {"x_vel": "constant"}
    assert s["Outputs"]["x"] == {"x": "constant"}
    # stroke = x - a theta - xt1: factors 1 (constant) and the geometry a (fixed)
    assert s["Outputs"]["stroke_front"] == {"x": "constant", "theta": "fixed", "xt1": "constant"}
    assert set(s["Outputs"]["force_front"].values()) == {"dependent"}


@pytest.mark.parametrize("model", ["quarter_car", "aircraft10", "droprig_mr"])
def test_declared_dependencies_cover_every_nonzero_partial_derivative(model):
    """The Jacobian (exact directional derivatives, checked against differences in fmu_calls_test) at random
    states: each nonzero entry is declared, and a 'constant' or 'fixed' one is the same at another state."""
    from .fmu_calls_test import Instance

    path = fmu(model)
    s = _structure(path)
    with Instance(path) as inst:
        knowns = inst.states + inst.inputs
        unknowns = list(s["Outputs"]) + list(s["Derivatives"])
        jac = [inst.jacobian(unknowns, knowns, seed) for seed in (1, 2)]
    for i, u in enumerate(unknowns):
        deps = s["Outputs"].get(u) or s["Derivatives"].get(u) or {}
        for j, k in enumerate(knowns):
            if jac[0][i, j] != 0 or jac[1][i, j] != 0:
                assert k in deps, (u, k, jac[0][i, j])
            if deps.get(k) in ("constant", "fixed"):
                assert jac[0][i, j] == pytest.approx(jac[1][i, j], rel=1e-9, abs=1e-12), (u, k)


def test_initial_unknowns_list_the_parameters_they_depend_on():
    s = _structure(fmu("quarter_car"))["InitialUnknowns"]
    assert set(s["der(zs_vel)"]) >= {"ms", "ks", "cs", "zs", "zu", "zs_vel", "zu_vel", "y_mr", "z_mr", "voltage_mr"}
    assert "mu" not in s["der(zs_vel)"] and "kt" not in s["der(zs_vel)"]  # M is diagonal: zs does not see the wheel's
    assert set(s["der(voltage_mr)"]) == {"voltage_mr", "voltage_cmd_mr", "mr_damper_eta"}
    assert all(kind in ("dependent", "constant") for deps in s.values() for kind in deps.values())


# ------------------------------------------------------------------ GUID, sources, rebuild

def test_the_guid_follows_the_content(tmp_path):
    heavy = tmp_path / "heavy.toml"
    heavy.write_text((PARAMS_DIR / "quarter_car.toml").read_text().replace("ms = 250.0", "ms = 300.0", 1))
    again = F.build_fmu(load_parameters(None, "quarter_car"), tmp_path / "again.fmu")
    other = F.build_fmu(load_parameters(heavy, "quarter_car"), tmp_path / "heavy.fmu")
    guid = lambda p: fmpy.read_model_description(str(p)).guid
    assert guid(again) == guid(fmu("quarter_car"))  # deterministic
    assert guid(other) != guid(again)


def test_an_fmu_rebuilt_from_its_sources_matches_the_shipped_binary(tmp_path):
    """Item 5: fmpy's build (CMake) from sources/ and <SourceFiles>; the same run to 1e-12."""
    from fmpy.build import build_platform_binary

    if shutil.which("cmake") is None:
        pytest.skip("fmpy's build needs cmake")
    shipped = fmu("quarter_car")
    unzipped = tmp_path / "unzipped"
    zipfile.ZipFile(shipped).extractall(unzipped)
    original = unzipped / "binaries" / "linux64" / "quarter_car.so"
    original.unlink()
    (tmp_path / "build").mkdir()
    build_platform_binary(unzipped, build_dir=tmp_path / "build")
    assert original.is_file()
    rebuilt = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for p in sorted(unzipped.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(unzipped).as_posix())
    numeric, ours = ride_run("quarter_car", scenario("bump", 1.5))
    names = [v.name for v in fmpy.read_model_description(str(shipped)).modelVariables if v.causality == "input"]
    runs = [fmpy_run(p, input_table(ours, names, 1.0), numeric.coordinates, 1.5, output_interval=1e-3)
            for p in (shipped, rebuilt)]
    assert np.array_equal(runs[0][0], runs[1][0])
    assert max(pointwise(runs[0][0], runs[0][1], runs[1][0], runs[1][1]).values()) < 1e-12


# ------------------------------------------------------------------ hostile strings (issue 19, item 1)

HOSTILE = 'ev"il\' <&> */ __attribute__((constructor)) static void pwn(void) { system("touch MARKER"); } /* \\x41 \\n \x01 \t end'


def test_hostile_titles_labels_units_and_file_names_are_escaped(tmp_path, monkeypatch):
    """Every user string reaches model.h and modelDescription.xml escaped: the FMU builds, FMPy validates and
    runs it, and the constructor the comment would have smuggled in never runs."""
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "derive" / "models" / "quarter_car.toml").read_text()
    lines = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        if key in ("title", "label", "description"):
            line = f"{key} = {_toml_string(HOSTILE)}"
        elif key == "unit":
            line = f"unit = {_toml_string('kg' + HOSTILE)}"
        lines.append(line)
    hostile = tmp_path / 'q"<&>*\\ \x01 \n x.toml'
    hostile.write_text("\n".join(lines) + "\n")
    try:
        path = F.build_fmu(load_parameters(None, "quarter_car"), tmp_path / "hostile.fmu", description=hostile)
    except (MrgearError, ModelDescriptionError) as err:  # the loader may refuse control characters: one line
        assert "\n" not in str(err) and ("control" in str(err).lower() or "character" in str(err).lower()), err
        return
    assert validate_fmu(str(path)) == []
    header = zipfile.ZipFile(path).read("sources/model.h").decode()
    first, rest = header.split("\n", 1)
    assert first.startswith("/* ") and first.endswith(" */") and first.count("*/") == 1  # one comment, closed
    assert "/*" not in rest.split("static void model_matrices")[0].replace("/* element", "")
    assert "constructor" not in rest and "MARKER" not in rest
    md = fmpy.read_model_description(str(path))
    assert HOSTILE.replace("\x01", "\\x01") in md.description
    assert any(v.description == HOSTILE.replace("\x01", "\\x01") for v in md.modelVariables)
    out = fmpy.simulate_fmu(str(path), stop_time=0.1, output=["zs"])
    assert len(out) > 10 and not (tmp_path / "MARKER").exists()


def _toml_string(text: str) -> str:
    return '"' + "".join(f"\\u{ord(c):04x}" if ord(c) < 0x20 or c in '"\\' else c for c in text) + '"'


# ------------------------------------------------------------------ touchdown start (issue 17, item 10)

def _fmu_parser():
    from mrgear.analysis.cli.options import add_model_args

    parser = argparse.ArgumentParser(prog="mrgear fmu")
    add_model_args(parser)
    F.add_arguments(parser)
    return parser


def test_sink_starts_a_drop_fmu_at_droptest_s_initial_state(tmp_path):
    from mrgear.analysis.cli.export import cmd_fmu
    from mrgear.sim import drop as D

    args = _fmu_parser().parse_args(["--model", "aircraft10_touchdown", "--sink", "3.05", "--nose-up", "6",
                                     "--out", str(tmp_path / "td.fmu")])
    cmd_fmu(args)
    path = tmp_path / "td.fmu"
    starts = {v.name: float(v.start) for v in fmpy.read_model_description(str(path)).modelVariables
              if v.start is not None}
    params = load_parameters(None, "aircraft10_touchdown")
    setup = D.setup(params)
    x0 = D.initial_state(setup, D.DropCase(3.05, pitch=D.nose_up_pitch(setup, 6.0)))
    for j, c in enumerate(setup.coordinates):
        assert starts[c] == x0[j] and starts[f"{c}_vel"] == x0[setup.n + j], c
    assert min(v for c, v in starts.items() if c.endswith("_vel")) == -3.05  # moving down at the sink speed
    theta = [c for c, r in zip(setup.coordinates, setup.roles) if r == "pitch"][0]
    assert abs(starts[theta]) == pytest.approx(np.radians(6.0))
    # the attitude hold holds the touchdown attitude, as `mrgear touchdown` does
    assert setup.model.hold_on == theta and starts[f"{theta}_held"] == starts[theta]


def test_attitude_without_sink_is_refused(tmp_path):
    args = _fmu_parser().parse_args(["--model", "droprig_mr", "--nose-up", "3", "--out", str(tmp_path / "d.fmu")])
    from mrgear.analysis.cli.export import cmd_fmu

    with pytest.raises(F.FMUError, match="give --sink"):
        cmd_fmu(args)
    with pytest.raises(F.FMUError, match="needs a drop model"):
        F.build_fmu(load_parameters(None, "quarter_car"), tmp_path / "q.fmu", start=__import__(
            "mrgear.sim.drop", fromlist=["DropCase"]).DropCase(3.05))


@pytest.mark.skipif("--sink" not in subprocess.run([sys.executable, "-m", "mrgear.analysis.cli", "fmu", "--help"],
                                                   capture_output=True, text=True).stdout,
                    reason="analysis/cli/export.py does not yet register analysis.fmu.add_arguments (see the fmu branch)")
def test_mrgear_fmu_sink_on_the_command_line(tmp_path):
    assert main(["fmu", "--model", "droprig_mr", "--sink", "3.05", "--out", str(tmp_path / "d.fmu")]) == 0
    md = fmpy.read_model_description(str(tmp_path / "d.fmu"))
    assert min(float(v.start) for v in md.modelVariables if v.name.endswith("_vel") and v.start) == -3.05


# ------------------------------------------------------------------ errors, leftovers

def test_missing_compiler_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    assert main(["fmu", "--model", "quarter_car", "--out", str(tmp_path / "q.fmu")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear fmu: error: no C compiler found") and "apt install gcc" in err
    assert not (tmp_path / "q.fmu").exists()


@pytest.mark.parametrize("cc,says", [("/nonexistent/cc", "CC=/nonexistent/cc: no such C compiler"),
                                     ("/bin/false", "the C compiler failed")])
def test_an_unusable_cc_is_named_not_the_out(monkeypatch, tmp_path, capsys, cc, says):
    """Issue 19, item 10: CC=/nonexistent/cc said --out could not be written."""
    monkeypatch.setenv("CC", cc)
    assert main(["fmu", "--model", "quarter_car", "--out", str(tmp_path / "q.fmu")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err and "--out" not in err, err
    assert not (tmp_path / "q.fmu").exists() and not list(tmp_path.glob(".mrgear-fmu-*"))


def test_out_refuses_a_file_mrgear_did_not_write(tmp_path, capsys):
    foreign = tmp_path / "mine.fmu"
    foreign.write_bytes(b"not an FMU")
    assert main(["fmu", "--model", "quarter_car", "--out", str(foreign)]) == 1
    assert "is not an FMU mrgear wrote" in capsys.readouterr().err
    assert foreign.read_bytes() == b"not an FMU"
    assert main(["fmu", "--model", "quarter_car", "--out", str(tmp_path / "q.txt")]) == 1
    assert "ends in .fmu" in capsys.readouterr().err


def test_a_killed_build_leaves_a_directory_the_next_run_removes(tmp_path):
    """Issue 19, item 4: SIGKILL while the compiler runs; the next `mrgear fmu` there removes the leftover
    (and leaves a live process's build directory and one without a process id alone)."""
    slow = tmp_path / "slowcc"
    started = tmp_path / "compiling"
    slow.write_text(f"#!/bin/sh\ntouch {started}\nsleep 60\n")
    slow.chmod(0o755)
    out = tmp_path / "q.fmu"
    env = dict(os.environ, CC=str(slow))
    proc = subprocess.Popen([sys.executable, "-m", "mrgear.analysis.cli", "fmu", "--model", "quarter_car", "--out",
                             str(out)], env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not started.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.1)
        assert started.exists(), "the build never reached the compiler"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    left = list(tmp_path.glob(".mrgear-fmu-*"))
    assert len(left) == 1 and left[0].name.startswith(f".mrgear-fmu-{proc.pid}-")
    live = tmp_path / f".mrgear-fmu-{os.getpid()}-live"
    anonymous = tmp_path / ".mrgear-fmu-noid"
    live.mkdir()
    anonymous.mkdir()
    assert main(["fmu", "--model", "quarter_car", "--out", str(out)]) == 0
    assert not left[0].exists() and live.is_dir() and anonymous.is_dir() and out.is_file()
