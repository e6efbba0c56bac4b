"""Every value of every shipped input file replaced by a value of every other TOML type: one error line or a run.

Issue 19 found ``scenario = 5`` and ``components = ["sine"]`` ending in tracebacks.  Here each leaf and each
table of the shipped parameter, gains, scenario and model files is replaced, one at a time, by an integer, a
fraction, a negative number, a string, a boolean, arrays, tables, a date and a string with a control character,
and read by its loader: it is accepted, or refused with one line (a MrgearError or ModelDescriptionError) that
names the file.  Never another exception.
"""

from __future__ import annotations

import copy
import datetime
import tomllib
from pathlib import Path

import pytest

from mrgear.derive.description import ModelDescriptionError, load_model
from mrgear.sim.errors import MrgearError
from mrgear.sim.gains import load_gains
from mrgear.sim.parameters import load_parameters
from mrgear.sim.road import load_scenario

from .toml_writer import dumps

ROOT = Path(__file__).resolve().parent.parent
WRONG = [5, 0.5, -1, "x", True, [1.0], ["sine"], {"a": 1.0}, [{"a": 1.0}], datetime.date(2020, 1, 1), "a\x1bb"]
PER_TIRE = {"scenario": {"duration": 2.0, "taxi_speed": 10.0},
            "tire": [{"components": [{"type": "sine", "amplitude": 0.01, "frequency": 2.0, "onset": 0.1},
                                     {"type": "bump", "height": 0.01, "duration": 0.2}]}] * 3}


def _paths(data, prefix=()):
    """Every key (of tables) and index (of arrays) below ``data``, outermost first."""
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for key, value in items:
        yield prefix + (key,)
        yield from _paths(value, prefix + (key,))


def _mutated(data, path, new):
    out = copy.deepcopy(data)
    target = out
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = new
    return out


def _loaders():
    ride = load_parameters(None, "aircraft10").numeric()
    drop = load_parameters(None, "droprig_mr").numeric()
    files = [(ROOT / f"params/{m}.toml", lambda p, m=m: load_parameters(p, m)) for m in ("aircraft10", "droprig_mr")]
    files += [(ROOT / "params/aircraft10.gains.toml", lambda p: load_gains(p, ride)),
              (ROOT / "params/droprig_mr.gains.toml", lambda p: load_gains(p, drop))]
    files += [(ROOT / f"scenarios/{s}.toml", lambda p: load_scenario(p, ride)) for s in ("paper", "bump", "rough_c")]
    files += [(None, lambda p: load_scenario(p, ride))]  # a per-tire scenario
    files += [(ROOT / f"derive/models/{m}.toml", load_model) for m in ("quarter_car", "droprig")]
    return files


#: the files whose walk runs models (seconds each): slow; the other files' walks stay in the fast lane
SLOW_FILES = {"aircraft10", "quarter_car", "droprig"}
FILES = ["aircraft10", "droprig_mr", "gains", "drop-gains", "paper", "bump", "rough_c", "per-tire", "quarter_car", "droprig"]


@pytest.mark.parametrize("index", [pytest.param(i, id=name, marks=pytest.mark.slow if name in SLOW_FILES else ())
                                   for i, name in enumerate(FILES)])
def test_every_wrong_type_anywhere_is_one_line_or_accepted(index, tmp_path):
    source, load = _loaders()[index]
    raw = PER_TIRE if source is None else tomllib.loads(source.read_text())
    path = tmp_path / "input.toml"
    cases = refused = 0
    for where in list(_paths(raw)):
        for new in WRONG:
            path.write_text(dumps(_mutated(raw, where, new)))
            cases += 1
            try:
                load(path)
            except (MrgearError, ModelDescriptionError) as err:
                refused += 1
                message = str(err)
                assert "\n" not in message and str(path) in message, (where, new, message)
            except Exception as err:  # noqa: BLE001 - the point of the test
                pytest.fail(f"{where} = {new!r}: {type(err).__name__}: {err}")
    assert cases >= 50 and refused >= cases // 2, (cases, refused)
