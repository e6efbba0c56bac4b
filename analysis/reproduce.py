"""`mrgear reproduce`: every result of the paper into results/, then REPORT.md."""

from __future__ import annotations

import logging
import time
from pathlib import Path

from mrgear.sim.errors import MrgearError


logger = logging.getLogger(__name__)


def _fmu(out: Path, params, scenario) -> None:
    """Export the paper's model as an FMU and run it with FMPy beside mrgear (constant 1 V)."""
    from mrgear.sim.controllers import build
    from mrgear.sim.simulate import simulate

    from . import fmu, fmu_check

    try:
        import fmpy  # noqa: F401
    except ImportError:
        logger.warning("[reproduce] fmu skipped: pip install 'mrgear[fmu]' for FMPy")
        return
    model = params.numeric()
    result = simulate(params, scenario, build("constant:1", model, None))
    inputs = simulate(params, scenario, build("constant:1", model, None), dt=1e-4, record_rate=fmu_check.INPUT_RATE)
    out.parent.mkdir(parents=True, exist_ok=True)
    path = fmu.build_fmu(params, out.parent / f"{params.model}.fmu")
    theirs = fmu_check.fmpy_response(path, result, 1.0, model.coordinates, inputs=inputs)
    fmu_check.report(result, theirs, out, path.name, 1.0, model.roles.body + model.roles.with_role("occupant")[:1])


def _touchdown(out: Path, model_name: str, sink: float, nose_up_deg: float) -> None:
    """The jet landing at ``sink`` (m/s), ``nose_up_deg`` nose up, with every touchdown law."""
    from mrgear.sim.drop import default_laws
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters

    from . import droptest

    params = load_parameters(None, model_name)
    model = params.numeric()
    droptest.run_touchdown(params, out, sink, nose_up_deg, 0.0, default_laws(model),
                            load_gains(None, model, params.source))


def _drops(results: Path, models: dict[str, str], sinks: list[float]) -> None:
    """Drops at ``sinks`` (CS/FAR 25.473 3.05 m/s, 25.723 3.66 m/s) of each rig, into ``results/<key>``."""
    from mrgear.sim.drop import default_laws
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters

    from . import droptest

    for sub, name in models.items():
        params = load_parameters(None, name)
        model = params.numeric()
        droptest.run_droptest(params, results / sub, sinks, default_laws(model),
                              load_gains(None, model, params.source))


#: How each step runs: (context, the step's directory, its settings) -> None; context holds the paper model's
#: parameters, scenario and gains and the results directory.
RUNNERS = {
    "modal": lambda c, out, o: _lazy("modal_report").run(c["params"], out),
    "hysteresis": lambda c, out, o: _lazy("hysteresis").run(c["params"].damper, out),
    "compare": lambda c, out, o: _lazy("compare").run(c["params"], c["scenario"], c["laws"](o["controllers"]), out),
    "tune": lambda c, out, o: _lazy("tune").run(c["params"], c["scenario"], c["pso"](o), out, c["gains"]),
    "freq": lambda c, out, o: _lazy("freq_report").run(c["params"], out, sine_points=o["sine_points"]),
    "sweep": lambda c, out, o: _lazy("sweep").run_default(out, c["params"], quick=o["quick"]),
    "droptest": lambda c, out, o: _drops(c["results"], o["models"], o["sinks"]),
    "touchdown": lambda c, out, o: _touchdown(out, o["model"], o["sink"], o["nose_up_deg"]),
    "validate": lambda c, out, o: _lazy("validation").run_validation(_lazy("validation").load_drops(), out,
                                                                     sensitivity=o["sensitivity"]),
    "fmu": lambda c, out, o: _fmu(out, c["params"], c["scenario"]),
    "bench": lambda c, out, o: _lazy("bench").run(c["params"], out, **o),
}


def _lazy(module: str):
    import importlib

    return importlib.import_module(f"{__package__}.{module}")


def run(out: Path, quick: bool = False) -> None:
    """Every step of the recipe (analysis/paper/recipe.toml) into ``out``, then ``out/REPORT.md``."""
    from mrgear.derive.codegen import generate
    from mrgear.derive.description import shipped_models
    from mrgear.sim.atomic import note_run
    from mrgear.sim.controllers import build
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters
    from mrgear.sim.pso import PSOSettings
    from mrgear.sim.road import load_scenario

    from . import report

    from .paper_data import PAPER_DIR, RECIPE, load_recipe

    out = Path(out)
    paper_model, steps = load_recipe(quick)
    unknown = [s.command for s in steps if s.command not in RUNNERS]
    if unknown:
        raise MrgearError(f"{PAPER_DIR / RECIPE}: step(s) {unknown}: no such step; known: {sorted(RUNNERS)}")
    for name in shipped_models():  # writes only what is stale, before anything loads a generated module
        generate(name)
    params = load_parameters(None, paper_model)
    note_run(**params.provenance())
    model = params.numeric()
    gains = load_gains(None, model, params.source)
    context = {"params": params, "scenario": load_scenario(None, model), "gains": gains, "results": out,
               "laws": lambda names: [build(name, model, gains) for name in names],
               "pso": lambda o: PSOSettings(particles=o["particles"], iterations=o["iterations"])}
    for step in steps:
        t0 = time.perf_counter()
        logger.info(f"[reproduce] {step.command} ...")
        RUNNERS[step.command](context, out / step.out, step.settings)
        logger.info(f"[reproduce] {step.command} done in {time.perf_counter() - t0:.1f} s")
    logger.info(f"[reproduce] wrote {report.write(out)}")
