"""Voltage laws for the MR elements: one module per law, and the registry every command builds them from.

``build("pid", model, gains)`` is what every command calls: a law gets one value
per MR element of *this* model, from the gains file (sim.gains) when it has a
section for the law, else the law's generic defaults; a law the model cannot run
(it lacks what the law measures, or has no MR element) is refused in one line.
Each law is one module: its :class:`~sim.controllers.base.Controller`, its
compiled ``command`` (sim.controllers.dispatch) and its
:class:`~sim.controllers.base.LawSpec`.
"""

from __future__ import annotations

from dataclasses import replace

from . import constant, force_tracking, fuzzy, groundhook, hybrid, lqr, pid, skyhook
from .base import CONTROLLED_KINDS, Controller, ControllerError, LawSpec, controlled_forces
from .constant import ConstantVoltage, Passive, PassiveOn, constant_law, parse_constant
from .force_tracking import ForceTracking
from .fuzzy import FuzzyController
from .groundhook import Groundhook
from .hybrid import Hybrid
from .lqr import LQRClipped, design_lqr
from .pid import PIDHeaviside
from .schema import LawGains, LawSchema
from .skyhook import SkyhookContinuous, SkyhookOnOff

#: Every law, in the order help texts list them.
LAWS: tuple[LawSpec, ...] = (constant.PASSIVE, constant.CONSTANT, constant.PASSIVE_ON, pid.SPEC, fuzzy.SPEC,
                             skyhook.ON_OFF_SPEC, skyhook.CONTINUOUS_SPEC, groundhook.SPEC, hybrid.SPEC, lqr.SPEC,
                             force_tracking.SPEC)
_BY_NAME = {law.name: law for law in LAWS}
assert len({law.name for law in LAWS}) == len(LAWS)
#: The laws with a section of their own in a gains file (constant:V has none).
SCHEMAS = {law.name: law.schema for law in LAWS if law.name not in ("passive", "constant:V")}
#: Kernel codes are shared only by the constant family.
assert len({law.kind for law in LAWS if law.kind != constant.KIND}) == len(LAWS) - 3


def law_names() -> list[str]:
    return [law.name for law in LAWS]


def spec(name: str) -> LawSpec:
    """The registry entry of law ``name`` (``constant:1.5`` is the ``constant:V`` entry)."""
    if name.startswith("constant:"):
        return constant.CONSTANT
    if name == "skyhook-onoff":
        return skyhook.ON_OFF_SPEC
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ControllerError(f"unknown controller '{name}' (known: {', '.join(law_names())})") from None


def param_length(kind: int, n: int, nm: int, ng: int) -> int:
    """How many kernel parameters a law of ``kind`` takes on a model of n coordinates, nm MR elements, ng inputs."""
    for law in LAWS:
        if law.kind == kind:
            return law.param_length(n, nm, ng)
    raise ControllerError(f"no law of kernel kind {kind}")


def build(name: str, model, gains=None, params=None) -> Controller:
    """The law ``name`` for ``model`` (a sim.model.NumericModel), with its gains from ``gains`` (sim.gains.Gains).

    ``params`` (its ModelParameters) is needed by laws designed on the linearised
    model (lqr) when the model has tires or struts.  A law the model cannot run
    raises :class:`ControllerError` saying what is missing.
    """
    entry = spec(name)
    reason = entry.requires(model)
    if reason:
        raise ControllerError(f"law '{name}' cannot run on model '{model.name}': {reason}")
    if name.startswith("constant:"):
        return constant_law(name)
    law = gains.get(entry.name) if gains is not None else None
    if entry is lqr.SPEC:
        controller = lqr._build(model, law, params)
    elif entry.name == "pid" and law is None and gains is not None:
        controller = _pid_without_gains(model, gains)
    else:
        controller = entry.build(model, law)
    if gains is not None and gains.source:  # provenance: the file read, its bytes' hash, and the table used
        controller = replace(controller, gains_file=(str(gains.source), gains.sha256,
                                                     f"[{entry.name}]" if law is not None else None))
    return controller


def _pid_without_gains(model, gains):
    try:
        return pid.SPEC.build(model, None)
    except ControllerError as err:
        files = gains.looked  # read from no file: the default files it looked for
        if not files:
            where = f"{gains.source} has no [pid] table"
        elif len(files) == 1:
            where = f"no --gains was given and {files[0]} does not exist"
        else:
            where = f"no --gains was given and neither {' nor '.join(files)} exists"
        raise ControllerError(f"{err}; {where}") from None


__all__ = ["LAWS", "SCHEMAS", "law_names", "spec", "param_length", "build", "Controller", "ControllerError",
           "LawSpec", "LawGains", "LawSchema", "CONTROLLED_KINDS", "controlled_forces", "ConstantVoltage", "Passive",
           "PassiveOn", "constant_law", "parse_constant", "PIDHeaviside", "FuzzyController", "SkyhookOnOff",
           "SkyhookContinuous", "Groundhook", "Hybrid", "LQRClipped", "design_lqr", "ForceTracking"]
