"""The simulation core from Python: a model's kernel, its arguments, and runs single or batched.

A kernel is written for a model's :class:`~sim.core.structure.Structure` by
:mod:`sim.core.writer` at first use, into a cache directory keyed by the code of
``mrgear.sim`` and the text of the generated module, so that any edit of the
model description (which changes its generated module) or of ``sim/`` writes and
compiles a new one, and unchanged code loads from numba's cache beside it.

A run takes a few named tuples (the kernel's arguments):

* :class:`Plant`: the parameter values the kernel reads (the structural
  product's non-zeros, strokes, top points, element rows, Bouc-Wen tables,
  energy matrices, the laws' measurement references);
* :class:`Inputs`: the prescribed channels (runway displacement per input, lift
  factor) and their rates on the half-step grid, with the breakpoint intervals;
* :class:`Steps`: step, number of steps, record and control periods in steps;
* :class:`Law`: a voltage law's kind, parameters, table and voltage limit.

:func:`run_batch` runs any number of runs, on a thread pool over the cores (each
kernel call releases the GIL); a batch of one runs in the calling thread.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import NamedTuple, Sequence

import numpy as np

from .. import code_digest
from ..errors import MrgearError
from ..mr_damper import DAMPER_LENGTH
from .ahead import compile_ahead
from .integrator import CAUSE_NONFINITE_RATE, CAUSE_SUBSTEP_CAP, MAX_SUBSTEPS, STATUS_OK
from .structure import Structure, structure
from .writer import ENERGY_MATRICES, constants, kernel_source, plant_layout


class Plant(NamedTuple):
    """Parameter values of one run: one array, its blocks laid out by sim.core.writer.plant_layout.

    The blocks: the non-zeros of ``G = M^-1 [-K, -C, B_F, B_g, B_gd, Q_gravity, Q_lift, B_h, B_hd]``,
    of ``S``, ``S_g`` and ``A_top``; each element's row (sim.force_elements); each MR
    element's Bouc-Wen table; the non-zeros of the energy matrices; each MR element's
    top-point reference (m), the displacement its law measures from.  (One array because a
    compiled call passes each array as seven machine words.)
    """

    values: np.ndarray


class Inputs(NamedTuple):
    """Prescribed channels (runway inputs, the lift factor, then any held reference attitude) of one run.

    ``grid``/``rate``: values and rates at t = j dt/2 (right-side values at a
    discontinuity).  A step listed in ``bp_step`` is integrated over its intervals
    ``bp_first .. bp_first + bp_count - 1``: spans (fractions of the step) and the
    values and rates at each interval's start (right side), middle and end (left side).
    """

    grid: np.ndarray     # (2 n_steps + 1, channels)
    rate: np.ndarray
    bp_step: np.ndarray  # (k,) int64, increasing
    bp_first: np.ndarray
    bp_count: np.ndarray
    iv_span: np.ndarray  # (m, 2)
    iv_val: np.ndarray   # (m, 3, channels)
    iv_rate: np.ndarray


class Steps(NamedTuple):
    dt: float            # s
    n_steps: int
    rec_every: int       # steps per record sample
    ctrl_every: int      # steps per control sample


class Law(NamedTuple):
    kind: int
    p: np.ndarray
    table: np.ndarray
    v_limit: float       # V


SUMMARY_COLUMNS = ("stroke_min", "stroke_max", "force_min", "force_max", "work_at_stroke_min", "first_contact",
                   "airborne", "lift_offs")
"""Per force element, over the run: stroke and force extremes (m, N; kernel convention), the element's
work up to its deepest stroke (J; with energy accounting), and for a tire the time of its first
contact (s; -1: never), the time it spent off the ground after that (s) and how often it left it."""


# ------------------------------------------------------------------ where kernels live

_cache_dir: Path | None = None
_lock = threading.Lock()
_loaded: dict[tuple[str, str, bool], ModuleType] = {}


def set_cache_dir(path: str | Path | None) -> None:
    """Where compiled kernels are kept (default ``$XDG_CACHE_HOME/mrgear``, ``~/.cache/mrgear``)."""
    global _cache_dir
    _cache_dir = None if path is None else Path(path).expanduser().resolve()


def cache_dir() -> Path:
    """The directory of compiled kernels (see :func:`set_cache_dir`)."""
    if _cache_dir is not None:
        return _cache_dir
    env = os.environ.get("MRGEAR_CACHE_DIR", "").strip()
    if env:
        return Path(env).expanduser().resolve()
    base = os.environ.get("XDG_CACHE_HOME", "").strip() or str(Path.home() / ".cache")
    return Path(base).expanduser().resolve() / "mrgear"


_digest: str | None = None


def _code_digest_once() -> str:
    global _digest
    if _digest is None:
        _digest = code_digest()
    return _digest


def _writable_dir(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return path
    except OSError:
        fallback = Path(tempfile.gettempdir()) / f"mrgear-kernels-{os.getuid()}" / path.name
        fallback.mkdir(parents=True, exist_ok=True)
        return fallback


def kernel_path(st: Structure, energy: bool, z_exponential: bool = True) -> Path:
    """Where the kernel source of ``st`` is written: keyed by the code of sim/ and the generated module."""
    digest = _code_digest_once()
    variant = ("energy" if energy else "plain") + ("" if z_exponential else "_rk4z")
    return cache_dir() / "kernels" / digest[:16] / f"{st.model}_{st.module_sha256[:16]}_{variant}.py"


def load_kernel(st: Structure, energy: bool, z_exponential: bool = True) -> ModuleType:
    """The compiled kernel module of ``st`` (written and compiled at first use, then cached)."""
    key = (st.model, st.module_sha256, energy, z_exponential)
    with _lock:
        if key in _loaded:
            return _loaded[key]
        path = kernel_path(st, energy, z_exponential)
        path = _writable_dir(path.parent) / path.name
        text = kernel_source(st, energy, _code_digest_once(), z_exponential)
        if not path.is_file() or path.read_text() != text:
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_text(text)
            tmp.replace(path)  # atomic: a concurrent process never reads half a kernel
        module = import_kernel_file(path)
        compile_ahead(module, path)  # a first compile: on two cores
        _loaded[key] = module
        return module


def import_kernel_file(path: Path) -> ModuleType:
    """Import the kernel file ``path`` as module ``mrgear_kernels.<stem>``.

    The same name in every process: code numba loads from its cache imports the module it was compiled in.
    """
    name = f"mrgear_kernels.{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------------ arguments

def plant_values(st: Structure, params, top_ref: np.ndarray | None = None) -> Plant:
    """The :class:`Plant` of one parameter set (``params``: sim.parameters.ModelParameters).

    Computed once per parameter set, structure and reference (a drop or a taxi run's set-up is
    otherwise mostly this); the plant is shared, and a kernel only reads it.
    """
    ref = None if top_ref is None else np.asarray(top_ref, dtype=float).ravel()
    key = ("plant", st.module_sha256, None if ref is None else ref.tobytes())
    return params.memo(key, lambda: _plant(st, params, ref))


def _plant(st: Structure, params, top_ref: np.ndarray | None) -> Plant:
    m = params.numeric()
    Minv = np.linalg.inv(m.M)
    wide = np.hstack([-m.K, -m.C, m.B_F, m.B_g, m.B_gd, m.Q_gravity[:, None], m.Q_lift[:, None], m.B_h, m.B_hd])
    G = Minv @ wide
    if not st.G.covers(G):
        raise MrgearError(f"model '{st.model}': the parameter values give the equations a non-zero where its "
                          "structure has none (a description whose generated module is out of date?)")
    full = {"M": m.M, "K": m.K, "C": m.C, "Bg": m.B_g, "Bgd": m.B_gd, "Kgg": m.K_gg, "Cgg": m.C_gg,
            "Qg": m.Q_gravity[:, None], "Ql": m.Q_lift[:, None], "Bh": m.B_h, "Bhd": m.B_hd, "Khh": m.K_hh,
            "Chh": m.C_hh}
    bw = np.array([params.damper_of(st.forces[e]).as_array() for e in st.mr]).reshape(st.nm, DAMPER_LENGTH)
    blocks = [st.G.values(G), st.S.values(m.S), st.Sg.values(m.S_g), st.A.values(m.A_top),
              params.element_rows().ravel(), bw.ravel()]
    blocks += [getattr(st, key).values(full[key]) for key in ENERGY_MATRICES]
    blocks.append(np.zeros(st.nm) if top_ref is None else top_ref)
    values = np.ascontiguousarray(np.concatenate(blocks))
    assert values.size == plant_layout(st)["end"]
    return Plant(values)


def no_breakpoints(channels: int) -> tuple:
    """The breakpoint fields of :class:`Inputs` for a run without any."""
    return (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)),
            np.zeros((0, 3, channels)), np.zeros((0, 3, channels)))


@dataclass
class RunOutput:
    """What one run returns: its records (or None), RMS and peak of every signal, the element summary."""

    status: tuple[int, int]
    records: np.ndarray | None
    rms: np.ndarray
    peak: np.ndarray
    summary: np.ndarray

    @property
    def ok(self) -> bool:
        return self.status[0] == STATUS_OK


_n_signals: dict[tuple[str, str, bool], int] = {}


def n_signals(st: Structure, energy: bool) -> int:
    """How many signals a run of ``st`` records (the kernel's NSIG)."""
    key = (st.model, st.module_sha256, energy)
    if key not in _n_signals:
        _n_signals[key] = int(constants(st, energy)["NSIG"])
    return _n_signals[key]


def run_batch(st: Structure, plants: Sequence[Plant], inputs: Sequence[Inputs], steps: Steps, laws: Sequence[Law],
              x0: np.ndarray, energy: bool, record: bool, z_exponential: bool = True,
              threads: int | None = None, extra_columns: int = 0) -> list[RunOutput]:
    """Run ``len(x0)`` runs; run b uses ``plants[b]``, ``inputs[b]``, ``laws[b]`` and ``x0[b]``.

    Lists of length one are shared by every run.  Runs go to a thread pool of
    ``threads`` workers (default: the machine's cores); a single run, or
    ``threads=1``, runs in the calling thread.  ``extra_columns``: the records get
    that many more columns after the kernel's signals, left for the caller to fill
    (derived signals without a copy of the whole record).
    """
    kernel = load_kernel(st, energy, z_exponential)
    runs = len(x0)
    nsig = n_signals(st, energy)
    nrec = steps.n_steps // steps.rec_every + 1
    pick = lambda seq, b: seq[b] if len(seq) > 1 else seq[0]  # noqa: E731

    def one(b: int) -> RunOutput:
        out = np.empty((nrec, nsig + extra_columns)) if record else np.empty((1, nsig))
        sumsq = np.zeros(nsig)
        peak = np.zeros(nsig)
        summary = np.zeros((st.nf, len(SUMMARY_COLUMNS)))
        status = kernel.run(pick(plants, b), pick(inputs, b), steps, pick(laws, b), x0[b], record, out, sumsq,
                            peak, summary)
        return RunOutput((int(status[0]), int(status[1])), out if record else None, np.sqrt(sumsq / nrec), peak,
                         summary)

    if runs == 1:
        return [one(0)]
    workers = threads or os.cpu_count() or 1
    if workers == 1:
        return [one(b) for b in range(runs)]
    with ThreadPoolExecutor(max_workers=min(workers, runs)) as pool:
        return list(pool.map(one, range(runs)))


def diverged_message(st: Structure, energy: bool, status: tuple[int, int], dt: float, label: str) -> str:
    """One line: when and why a run stopped (the state, or the cause), for every load case alike."""
    step, index = status
    if index == CAUSE_SUBSTEP_CAP:
        cause = (f"keeping the accuracy would need more than {MAX_SUBSTEPS} sub-steps of dt = {dt:g} s "
                 "(an MR valve's Bouc-Wen state reverses too fast: check for extreme parameters or runway amplitudes)")
    elif index == CAUSE_NONFINITE_RATE:
        cause = "an MR valve's Bouc-Wen rate is not a finite number (check for extreme parameters or runway amplitudes)"
    else:
        cause = (f"state '{st.state_names(energy)[index]}' is not finite (try a smaller step than dt = {dt:g} s, "
                 "check the parameters, or a strut's gas volume was exhausted)")
    return f"{label}: run diverged at t = {step * dt:.6g} s: {cause}; nothing was saved"


__all__ = ["Plant", "Inputs", "Steps", "Law", "RunOutput", "SUMMARY_COLUMNS", "structure", "load_kernel",
           "plant_values", "run_batch", "set_cache_dir", "cache_dir", "code_digest", "diverged_message",
           "no_breakpoints", "plant_layout", "STATUS_OK"]
