"""The Python front door (mrgear.api): its examples run, its parameters are documented, its checks are the CLI's.

The documentation check follows python-control's ``control/tests/docstrings_test.py``:
every parameter of every public function and method reachable from ``mrgear.__all__``
is in the docstring's Parameters section (and nothing is documented that the
signature does not have), and each has a Returns (when it returns) and an Examples
section.
"""

from __future__ import annotations

import dataclasses
import doctest
import inspect
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mrgear
from mrgear import api
from mrgear.analysis.cli import main

ROOT = Path(__file__).resolve().parent.parent
#: Words that say what unit a number has (or that it has none).
UNIT_WORDS = {"s", "m", "m/s", "Hz", "V", "N", "J", "deg", "degrees", "rad/s", "-", "factor", "count"}


# ------------------------------------------------------------------ examples run


@pytest.mark.slow  # the examples simulate several models
def test_api_examples_run_as_doctests():
    result = doctest.testmod(api, optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted >= 20
    assert result.failed == 0


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    [block] = re.findall(r"<!-- doctest:python -->\n```python\n(.*?)```", text, flags=re.S)
    return block


@pytest.mark.slow  # two runs of the aircraft
def test_readme_example_is_at_most_ten_lines_and_runs():
    block = readme_example()
    code = [line for line in block.splitlines() if line.startswith((">>> ", "... "))]
    assert len(code) <= 10
    test = doctest.DocTestParser().get_doctest(block, {}, "README.md", "README.md", 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test, clear_globs=False)
    assert runner.failures == 0 and runner.tries == len([line for line in code if line.startswith(">>> ")])
    fig = test.globs["fig"]
    lines = fig.axes[0].get_lines()
    assert [line.get_label() for line in lines] == ["passive", "fuzzy"]
    # the figure is the runs' bounce, point by point
    runs = test.globs["runs"]
    np.testing.assert_array_equal(lines[0].get_ydata(), runs["passive"]["x"] * 1e3)


# ------------------------------------------------------------------ results carry names and units


def test_a_run_carries_its_signals_with_units():
    model = mrgear.load_model("quarter_car")
    run = model.simulate("bump", "constant:2", duration=1.0)
    assert run.unit("zs") == "m" and run.unit("zs_acc") == "m/s^2" and run.unit("force_mr") == "N"
    assert run.rms("zs") == pytest.approx(float(np.sqrt(np.mean(run["zs"] ** 2))), rel=1e-15)
    with pytest.raises(KeyError, match="no signal 'nope'"):
        run.unit("nope")


def test_to_dataframe_keeps_names_units_and_time():
    pd = pytest.importorskip("pandas")
    run = mrgear.load_model("quarter_car").simulate("bump", duration=1.0)
    frame = run.to_dataframe()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == run.names and frame.attrs["units"]["zs_acc"] == "m/s^2"
    np.testing.assert_array_equal(frame.index.to_numpy(), run.t)
    np.testing.assert_array_equal(frame["zs"].to_numpy(), run["zs"])


def test_without_pandas_to_dataframe_is_one_line(monkeypatch):
    run = mrgear.load_model("quarter_car").simulate("bump", duration=1.0)
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas then raises ImportError
    with pytest.raises(mrgear.MrgearError, match="needs pandas"):
        run.to_dataframe()


def test_api_and_cli_give_the_same_numbers(tmp_path, capsys):
    """model.simulate is what `mrgear simulate` runs: signals.csv holds the API's signals to its 9 digits."""
    model = mrgear.load_model("quarter_car")
    run = model.simulate("bump", "constant:2", duration=5.0)
    out = tmp_path / "run"
    assert main(["simulate", "--model", "quarter_car", "--scenario", str(ROOT / "scenarios/bump.toml"),
                 "--controller", "constant:2", "--out", str(out)]) == 0
    data = np.loadtxt(out / "signals.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 0], run.t, rtol=1e-8)
    np.testing.assert_allclose(data[:, 1:], run.data, rtol=1e-8, atol=1e-12)


def test_the_api_linear_views_are_the_commands_for_a_model_with_tires(tmp_path, capsys):
    """modes() and frequency_response() take tires at their static state, as `mrgear modal` and `freq` do (they had
    the bare matrices: a 0 rad/s mode and no ground input for quarter_car_liftoff, whose wheel rides on a tire)."""
    model = mrgear.load_model("quarter_car_liftoff")
    assert main(["modal", "--model", "quarter_car_liftoff", "--out", str(tmp_path / "modal")]) == 0
    rows = np.loadtxt(tmp_path / "modal" / "frequencies.csv", delimiter=",", skiprows=1, usecols=1)
    np.testing.assert_allclose(model.modes().omega, rows, rtol=1e-9)
    assert model.modes().omega[0] > 1.0
    # far below the body mode the body follows the ground: |zs / xg| = 1
    low = model.frequency_response(fmin=0.01, fmax=0.02, points=2)
    np.testing.assert_allclose(low.magnitude("zs"), 1.0, rtol=2e-3)
    # the landing's roll is the command's: refused on a model without a roll coordinate
    rig = mrgear.load_model("droprig")
    with pytest.raises(mrgear.MrgearError, match="has no roll coordinate"):
        rig.touchdown(nose_up=0, roll=2)


# ------------------------------------------------------------------ the CLI's checks, from Python


BAD_CALLS = [
    # (call on a model, message part): each is what an option of the CLI refuses
    (lambda m: m.frequency_response(voltage=7), "voltage 7.0: must be in [0, 5] V"),
    (lambda m: m.frequency_response(fmin=5, fmax=1), "fmin 5 must be below fmax 1"),
    (lambda m: m.frequency_response(tires="nose"), "unknown tire selection 'nose'"),
    (lambda m: m.hysteresis(voltages=[0, 6]), "voltages [6.0]: every voltage must be in [0, 5] V"),
    (lambda m: m.hysteresis(voltages=[]), "voltages: expected at least one number"),
    (lambda m: m.hysteresis(freq=float("inf")), "freq inf: expected a finite number"),
    (lambda m: m.hysteresis(cycles=0), "cycles 0: expected a whole number >= 1"),
    (lambda m: m.modes(damper_viscous=-1), "damper_viscous -1: a viscous coefficient must not be negative"),
    (lambda m: m.simulate(dt=0), "dt 0: expected a positive number"),
    (lambda m: m.simulate(controller="nosuch"), "nosuch"),
    (lambda m: m.simulate(solver="euler"), "solver 'euler'"),
    (lambda m: m.simulate("bump", duration=-1), "duration -1: expected a positive number"),
    (lambda m: m.tune(particles=1), "particles 1: expected a whole number >= 2"),
    (lambda m: m.tune(seed=-1), "seed -1: expected a whole number >= 0"),
    (lambda m: m.tune(law="skyhook"), "law 'skyhook': tunable laws are"),
    (lambda m: m.drop(), "is not a drop model"),
    (lambda m: m.fmu("x.zip"), "an FMU file name ends in .fmu"),
    (lambda m: m.fmu("x.fmu", nose_up=3), "give sink too"),
]


@pytest.mark.parametrize("call, message", BAD_CALLS)
def test_a_bad_argument_is_one_mrgear_error_line(call, message):
    model = _aircraft()
    with pytest.raises(mrgear.MrgearError) as err:
        call(model)
    text = str(err.value)
    assert message in text and "\n" not in text


def test_bad_drops_are_one_line():
    rig = mrgear.load_model("droprig_mr")
    for call, message in [(lambda: rig.drop(sink=-1), "sink -1"), (lambda: rig.drop(lift=-0.5), "lift -0.5"),
                          (lambda: rig.drop(clearance=float("nan")), "clearance nan"),
                          (lambda: rig.drop(controllers=["skyhook", "skyhook"]), "controllers named twice"),
                          (lambda: rig.touchdown(sink=0), "sink 0"), (lambda: rig.hysteresis(), "hysteresis()")]:
        with pytest.raises(mrgear.MrgearError, match=re.escape(message)):
            call()


def test_bad_files_are_one_line(tmp_path):
    bad = tmp_path / "params.toml"
    bad.write_text("not toml [")
    with pytest.raises(mrgear.MrgearError, match=re.escape(str(bad))):
        mrgear.load_model("quarter_car", params=bad)
    with pytest.raises(mrgear.MrgearError, match="gains file not found"):
        mrgear.load_model("quarter_car", gains=tmp_path / "none.toml")
    description = tmp_path / "m.toml"
    description.write_text("[model]\nname = 'm'\n[[coordinate]]\nname = 'q'\ninertia = '__import__(\"os\")'\n")
    with pytest.raises(mrgear.MrgearError):
        mrgear.derive(description)


def test_freq_report_refuses_what_the_cli_refuses(tmp_path, params):
    """The issue's example: freq_report.run(params, out, voltage=7) is refused, and nothing is written."""
    from mrgear.analysis import freq_report

    with pytest.raises(mrgear.MrgearError, match=re.escape("voltage 7: must be in [0, 5] V")):
        freq_report.run(params, tmp_path / "freq", voltage=7)
    with pytest.raises(mrgear.MrgearError, match="unknown tire selection"):
        freq_report.run(params, tmp_path / "freq", tires="nose")
    assert not (tmp_path / "freq").exists()


def test_sweep_and_hysteresis_refuse_what_the_cli_refuses(tmp_path, params):
    from mrgear.analysis import hysteresis, sweep

    with pytest.raises(mrgear.MrgearError, match="unknown runway class"):
        sweep.run(tmp_path / "s", params, ["passive"], [10.0], ["Z"], 1)
    with pytest.raises(mrgear.MrgearError, match="taxi speeds must be positive"):
        sweep.run(tmp_path / "s", params, ["passive"], [0.0], ["A"], 1)
    with pytest.raises(mrgear.MrgearError, match="every voltage must be in"):
        hysteresis.run(params.damper, tmp_path / "h", voltages=[-1])
    assert not any(tmp_path.iterdir())


_MODELS: dict = {}


def _aircraft():
    if "aircraft10" not in _MODELS:
        _MODELS["aircraft10"] = mrgear.load_model("aircraft10")
    return _MODELS["aircraft10"]


# ------------------------------------------------------------------ no import side effects


@pytest.mark.subprocess  # a fresh interpreter
def test_importing_mrgear_changes_nothing_in_the_process():
    """Neither the numba cache location nor the matplotlib backend change by importing any mrgear module."""
    code = (
        "import os, sys, matplotlib\n"
        "before = matplotlib.get_backend(), os.environ.get('NUMBA_CACHE_DIR'), dict(os.environ)\n"
        "import mrgear, mrgear.api, mrgear.sim.simulate, mrgear.sim.core.kernel, mrgear.analysis.plotting\n"
        "import mrgear.analysis.compare, mrgear.analysis.freq_report, mrgear.analysis.cli\n"
        "after = matplotlib.get_backend(), os.environ.get('NUMBA_CACHE_DIR'), dict(os.environ)\n"
        "print(before[0] == after[0], before[1] == after[1], before[2] == after[2])\n")
    env = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home()), "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out.split() == ["True", "True", "True"]


@pytest.mark.subprocess  # a fresh interpreter
def test_configure_sets_what_main_sets(tmp_path):
    code = ("import mrgear, matplotlib\n"
            f"mrgear.configure(cache_dir={str(tmp_path)!r}, backend='Agg')\n"
            "from mrgear.sim.core.kernel import cache_dir\n"
            "print(matplotlib.get_backend(), cache_dir())\n")
    env = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home()), "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    backend, directory = out.split()
    assert backend.lower() == "agg" and directory == str(tmp_path.resolve())


def test_derive_is_the_subpackage_and_callable():
    import mrgear.derive.codegen  # noqa: F401  (an import of a submodule must not replace the function)

    assert callable(mrgear.derive) and mrgear.derive("quarter_car") == []
    assert mrgear.derive.codegen.generate is not None


# ------------------------------------------------------------------ every public parameter documented


def public_callables():
    """(qualified name, object) of every function, class and public method reachable from mrgear.__all__."""
    out = []
    for name in mrgear.__all__:
        obj = getattr(mrgear, name)
        if name == "derive":
            obj = api.derive  # the subpackage calls it
        if inspect.isclass(obj) and issubclass(obj, Exception):
            continue
        out.append((f"mrgear.{name}", obj))
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if not member.startswith("_") and inspect.isfunction(value):
                    out.append((f"mrgear.{name}.{member}", value))
    return out


def sections(doc: str) -> dict[str, str]:
    """numpydoc sections of a docstring: title -> body."""
    parts = re.split(r"^(\w[\w ]*)\n-{3,}\n", doc, flags=re.M)
    return {title.strip(): body for title, body in zip(parts[1::2], parts[2::2])}


def documented_parameters(body: str) -> dict[str, str]:
    """``name : type`` entries (``a, b : type`` documents both) and their descriptions."""
    out, current = {}, []
    for line in body.splitlines():
        match = re.match(r"^(\w[\w, ]*?)\s*:\s*(.*)$", line)
        if match and not line.startswith(" "):
            current = [n.strip() for n in match.group(1).split(",")]
            for n in current:
                out[n] = match.group(2) + " "
        elif line.startswith(" ") and current:
            for n in current:
                out[n] += line.strip() + " "
    return out


@pytest.mark.parametrize("qualname, obj", public_callables(), ids=[q for q, _ in public_callables()])
def test_every_public_parameter_is_documented(qualname, obj):
    doc = inspect.getdoc(obj)
    assert doc, f"{qualname} has no docstring"
    found = sections(doc)
    target = obj.__init__ if inspect.isclass(obj) else obj
    record = dataclasses.is_dataclass(obj)  # a result type: its fields are its Attributes
    params = [p for p in inspect.signature(target).parameters if p != "self" and not p.startswith("_")]
    documented = documented_parameters(found.get("Attributes" if record else "Parameters", ""))
    missing = [p for p in params if p not in documented]
    assert not missing, f"{qualname}: parameters {missing} are not documented"
    if not record:
        stale = [p for p in documented if p not in params]
        assert not stale, f"{qualname}: documents {stale}, which it does not take"
    for p in params:  # a number says its unit (or that it has none)
        annotation = str(inspect.signature(target).parameters[p].annotation) if p in inspect.signature(
            target).parameters else ""
        if "float" in annotation or documented[p].startswith("float"):
            words = set(re.findall(r"[\w/^-]+|-", documented[p]))
            assert words & UNIT_WORDS, f"{qualname}: parameter {p} ({documented[p].strip()!r}) gives no unit"
    if inspect.isfunction(obj):
        returns = inspect.signature(obj).return_annotation
        if returns not in (None, "None", inspect.Signature.empty):
            assert "Returns" in found, f"{qualname} returns {returns} but has no Returns section"
    examples_needed = inspect.isfunction(obj) and qualname.count(".") == 1 or qualname.startswith("mrgear.Model.")
    if examples_needed:
        assert "Examples" in found, f"{qualname} has no Examples section"


def test_the_documentation_check_can_fail():
    def undocumented(alpha: float, beta: int) -> float:
        """Something.

        Parameters
        ----------
        alpha : float
            A length, m.
        """
        return alpha

    found = sections(inspect.getdoc(undocumented))
    assert set(documented_parameters(found["Parameters"])) == {"alpha"}  # beta is missing: the test above fails


def test_library_functions_refuse_bad_counts_and_settings(tmp_path, params):
    """What argparse refuses on the command line is refused by the library for a Python caller too."""
    from mrgear.analysis import hysteresis, sweep
    from mrgear.sim import drop as D
    from mrgear.sim.pso import PSOSettings

    for call, message in [
        (lambda: PSOSettings(particles=1), "PSO needs >= 2 particles"),
        (lambda: PSOSettings(seed=-1), "PSO seed -1"),
        (lambda: hysteresis.run(params.damper, tmp_path / "h", freq_hz=0), "freq_hz 0"),
        (lambda: hysteresis.run(params.damper, tmp_path / "h", cycles=0), "cycles 0"),
        (lambda: sweep.run(tmp_path / "s", params, ["passive"], [10.0], ["A"], 0), "seeds 0"),
        (lambda: sweep.run(tmp_path / "s", params, ["passive"], [10.0], ["A"], 1, duration=-8), "duration -8"),
        (lambda: sweep.run(tmp_path / "s", params, ["passive"], [10.0], ["A"], 1, ["", "M=0"]), "M"),
        (lambda: sweep.run(tmp_path / "s", params, ["passive"], [10.0], ["A"], 1, ["", "nosuch=2"]), "nosuch"),
    ]:
        with pytest.raises(mrgear.MrgearError, match=re.escape(message)):
            call()
    rig = mrgear.load_model("droprig")
    setup = D.setup(rig.params)
    with pytest.raises(mrgear.MrgearError, match="clearances"):
        D.run_drops(setup, [D.DropCase(3.0, clearance=-0.1)], [D.law("passive", setup)])
    assert not any(tmp_path.iterdir())


def test_the_api_tunes_the_fuzzy_law_as_the_command_does():
    model = mrgear.load_model("quarter_car")
    tuning = model.tune("bump", law="fuzzy", particles=3, iterations=1)
    assert tuning.law == "fuzzy" and tuning.names == ["log10_x_scale_mr", "log10_v_scale_mr", "vmax_mr"]
    assert np.isfinite(tuning.fitness) and tuning.fitness > 0
    assert set(tuning.gains.per_force["mr"]) == {"x_scale", "v_scale", "vmax"}
