"""`mrgear reproduce`: every result of the paper into results/, then REPORT.md."""

from __future__ import annotations

import time
from pathlib import Path


PAPER_MODEL = "aircraft10"  # the paper's study: reproduce runs on the paper's model


def run(out: Path, quick: bool = False) -> None:
    from mrgear.derive.codegen import generate
    from mrgear.derive.description import shipped_models
    from mrgear.sim.atomic import note_run
    from mrgear.sim.controllers.factory import build
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters
    from mrgear.sim.pso import PSOSettings
    from mrgear.sim.road import load_scenario

    from . import bench, compare, freq_report, hysteresis, modal_report, report, sweep, tune

    out = Path(out)
    for name in shipped_models():  # writes only what is stale, before anything loads a generated module
        generate(name)
    params = load_parameters(None, PAPER_MODEL)
    note_run(**params.provenance())
    model = params.numeric()
    scenario = load_scenario(None, model)
    gains = load_gains(None, model)
    controllers = [build(name, model, gains) for name in ("passive", "pid", "fuzzy")]
    steps = [
        ("modal", lambda: modal_report.run(params, out / "modal")),
        ("hysteresis", lambda: hysteresis.run(params.damper, out / "hysteresis")),
        ("compare", lambda: compare.run(params, scenario, controllers, out / "compare")),
        ("tune", lambda: tune.run(params, scenario, PSOSettings(particles=30, iterations=10 if quick else 50),
                                  out / "tune", gains)),
        ("freq", lambda: freq_report.run(params, out / "freq", sine_points=12 if quick else 28)),
        ("sweep", lambda: sweep.run_default(out / "sweep", params, quick=quick)),
        ("bench", lambda: bench.run(params, out / "bench", repeats=10, skip_reference=quick, tune=not quick)),
    ]
    for name, step in steps:
        t0 = time.perf_counter()
        print(f"[reproduce] {name} ...", flush=True)
        step()
        print(f"[reproduce] {name} done in {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"[reproduce] wrote {report.write(out)}")
