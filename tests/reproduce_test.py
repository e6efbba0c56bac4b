"""The paper's reproduction recipe (analysis/paper/recipe.toml) and `mrgear reproduce` following it."""


import pytest

from mrgear.analysis import paper_data, report, reproduce


def test_the_recipe_names_the_paper_sections_in_order():
    model, steps = paper_data.load_recipe()
    assert model == "aircraft10"
    assert report.paper_sections() == ("modal", "hysteresis", "compare", "tune", "freq")
    assert [s.command for s in steps][:5] == list(report.paper_sections())
    assert {s.command for s in steps} == set(reproduce.RUNNERS)  # every step runs, every runner is a step
    full = {s.command: s.settings for s in steps}
    quick = {s.command: s.settings for s in paper_data.load_recipe(quick=True)[1]}
    assert (full["tune"]["iterations"], quick["tune"]["iterations"]) == (50, 10)
    assert (full["freq"]["sine_points"], quick["freq"]["sine_points"]) == (28, 12)


def test_reproduce_runs_every_step_of_the_recipe_with_its_settings(tmp_path, monkeypatch):
    calls = []

    class Recorder:
        def __init__(self, module):
            self.module = module

        def __getattr__(self, name):
            return lambda *args, **kwargs: calls.append((self.module, name, args, kwargs))

    monkeypatch.setattr(reproduce, "_lazy", Recorder)
    monkeypatch.setattr(reproduce, "_drops", lambda *a: calls.append(("drops", a)))
    monkeypatch.setattr(reproduce, "_touchdown", lambda *a: calls.append(("touchdown", a)))
    monkeypatch.setattr(reproduce, "_fmu", lambda *a: calls.append(("fmu", a)))
    reproduce.run(tmp_path, quick=True)
    modules = [c[0] for c in calls]
    assert modules[:5] == ["modal_report", "hysteresis", "compare", "tune", "freq_report"]
    tune = next(c for c in calls if c[0] == "tune")
    assert (tune[2][2].particles, tune[2][2].iterations) == (30, 10)  # the quick settings
    assert tune[2][3] == tmp_path / "tune"
    drops = next(c for c in calls if c[0] == "drops")
    assert drops[1] == (tmp_path, {"droptest": "droprig_mr", "droptest_oleo": "droprig"}, [3.05, 3.66])
    bench = next(c for c in calls if c[0] == "bench")
    assert bench[3] == {"repeats": 10, "skip_reference": True, "tune": False, "first": False}
    assert (tmp_path / "REPORT.md").is_file()


def test_a_recipe_with_an_unknown_step_is_one_line(tmp_path, monkeypatch):
    from mrgear.sim.errors import MrgearError

    (tmp_path / "recipe.toml").write_text('[recipe]\nmodel = "aircraft10"\n[[step]]\ncommand = "dance"\nout = "x"\n')
    monkeypatch.setattr(paper_data, "PAPER_DIR", tmp_path)
    with pytest.raises(MrgearError, match=r"recipe.toml: step\(s\) \['dance'\]: no such step"):
        reproduce.run(tmp_path / "out")
    (tmp_path / "recipe.toml").write_text("[recipe\n")
    with pytest.raises(MrgearError, match="the reproduction recipe is unreadable"):
        paper_data.load_recipe()
