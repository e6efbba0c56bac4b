"""Shared by the FMU tests: FMUs built once per session, runway scenarios, mrgear's reference runs."""

from __future__ import annotations

import atexit
import hashlib
import shutil
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from mrgear.analysis.fmu import build_fmu
from mrgear.analysis.fmu_check import INPUT_RATE
from mrgear.sim.controllers import build
from mrgear.sim.parameters import load_parameters
from mrgear.sim.road import load_scenario
from mrgear.sim.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
_DIR = Path(tempfile.mkdtemp(prefix="mrgear-fmu-tests-"))
atexit.register(shutil.rmtree, _DIR, ignore_errors=True)
#: s to build each FMU (derivation + C compile), for the report
BUILD_SECONDS: dict[str, float] = {}

#: a 1 cm step (a half-cosine rise over 0.1 m) and a 3 cm, 2 m 1-cosine bump across both tracks,
#: 5 m ahead of the leading tire at 10 m/s (it meets them at 0.5 s)
RUNWAYS = {
    "step": '[[event]]\ntype = "step"\nposition = 5.0\nlength = 0.1\nheight = 0.01\n',
    "bump": '[[event]]\ntype = "bump"\nposition = 5.0\nlength = 2.0\nheight = 0.03\n',
}


@lru_cache(maxsize=None)
def fmu(model: str, cosim: bool = False, params: str | None = None, sink: float | None = None,
        nose_up: float = 0.0) -> Path:
    """The FMU of a shipped model (built once per session); ``sink``: starting at that touchdown (``nose_up`` deg)."""
    from mrgear.sim import drop as D

    name = (f"{model}{'_cs' if cosim else ''}{'_' + Path(params).stem if params else ''}{f'_sink{sink}' if sink else ''}"
            f"{f'_up{nose_up:g}' if nose_up else ''}")
    start = time.perf_counter()
    loaded = load_parameters(params, model)
    case = None if sink is None else D.DropCase(sink, pitch=D.nose_up_pitch(D.setup(loaded), nose_up))
    path = build_fmu(loaded, _DIR / f"{name}.fmu", cosim=cosim, start=case)
    BUILD_SECONDS[name] = time.perf_counter() - start
    return path


@lru_cache(maxsize=None)
def scenario(kind: str, duration: float) -> Path:
    path = _DIR / f"{kind}_{duration:g}.toml"
    path.write_text(f'[scenario]\nname = "{kind}"\nduration = {duration}\ntaxi_speed = 10.0\n'
                    f'[runway]\ntype = "smooth"\n{RUNWAYS[kind]}')
    return path


def ride_run(model: str, scenario_path: Path, controller: str = "constant:1", params: str | None = None):
    """mrgear's run (kernel at 0.1 ms, recorded at INPUT_RATE: the runway handed over and the reference)."""
    p = load_parameters(params, model)
    numeric = p.numeric()
    law = build(controller, numeric, None)
    return numeric, simulate(p, load_scenario(scenario_path, numeric), law, dt=1e-4, record_rate=INPUT_RATE)


def worst(scores: dict[str, float]) -> tuple[str, float]:
    name = max(scores, key=scores.get)
    return name, scores[name]


def zero_signals(result, names) -> list[str]:
    return [n for n in names if not np.any(result[n])]


def write_variant(base: str, replace: dict[str, str], append: str = "") -> Path:
    """A parameter file: the shipped ``params/<base>.toml`` with each key's text replaced, then ``append``."""
    text = (ROOT / "params" / f"{base}.toml").read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = _DIR / f"{base}_{hashlib.sha256((repr(replace) + append).encode()).hexdigest()[:8]}.toml"
    path.write_text(text + append)
    return path


#: droprig with a measured-style tire: a stiffening force table (the last slope beyond it) and a loss factor
TIRE_TABLE_VARIANT = ({"[element.tire]\nstiffness = 1.0e6             # N/m\n": "[element.tire]\nloss_factor = 0.15\n"},
                      "[element.tire.force_table]\ndeflection = [0.0, 0.02, 0.05, 0.1, 0.15]\n"
                      "force = [0.0, 15.0e3, 45.0e3, 110.0e3, 190.0e3]\n")
