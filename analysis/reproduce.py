"""`mrgear reproduce`: every result of the paper into results/, then REPORT.md."""

from __future__ import annotations

import time
from pathlib import Path


def run(out: Path, quick: bool = False) -> None:
    from derive.codegen import generate
    from derive.description import shipped_models
    from sim.controllers import FuzzyController, Passive, PIDHeaviside
    from sim.parameters import load_parameters
    from sim.pso import PSOSettings
    from sim.road import load_scenario

    from . import bench, compare, freq_report, hysteresis, modal_report, report, tune

    out = Path(out)
    params = load_parameters()
    scenario = load_scenario(None, params.values, 3)
    steps = [
        ("derive", lambda: [generate(m) for m in shipped_models()]),  # writes only what is stale
        ("modal", lambda: modal_report.run(params, out / "modal")),
        ("hysteresis", lambda: hysteresis.run(params.damper, out / "hysteresis")),
        ("compare", lambda: compare.run(params, scenario, [Passive(), PIDHeaviside(), FuzzyController()], out / "compare")),
        ("tune", lambda: tune.run(params, scenario, PSOSettings(particles=30, iterations=10 if quick else 50), out / "tune")),
        ("freq", lambda: freq_report.run(params, out / "freq", sine_points=12 if quick else 28)),
    ]
    try:
        from . import sweep
        steps.append(("sweep", lambda: sweep.run_default(out / "sweep", quick=quick)))
    except ImportError:
        pass
    steps.append(("bench", lambda: bench.run(out / "bench", repeats=10, skip_reference=quick, tune=not quick)))
    for name, step in steps:
        t0 = time.perf_counter()
        print(f"[reproduce] {name} ...", flush=True)
        step()
        print(f"[reproduce] {name} done in {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"[reproduce] wrote {report.write(out)}")
