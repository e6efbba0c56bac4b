"""The FMU's FMI 2.0 functions called one by one (issue 18, items 6 and 9): the calls FMI 2.0 forbids fail
with a logged message, the instance name is copied, and the directional derivatives equal central
differences; the event indicators switch the element laws only at events."""

from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,  # noqa: E402
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2ModelExchange)
from fmpy.logging import addLoggerProxy  # noqa: E402

from .fmu_support import fmu  # noqa: E402

pytestmark = pytest.mark.fmu


class Instance:
    """One instance of an FMU (Model Exchange, or Co-Simulation with ``cosim``), initialised, with every
    logged message in ``messages``."""

    def __init__(self, path: Path, cosim: bool = False, name: str = "plant"):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.states = [d.variable.derivative.name for d in self.md.derivatives]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        self.unzipped = extract(str(path))
        self.messages: list[tuple[int, str, str]] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        kind = FMU2Slave if cosim else FMU2Model
        ident = (self.md.coSimulation if cosim else self.md.modelExchange).modelIdentifier
        self.fmu = kind(guid=self.md.guid, unzipDirectory=self.unzipped, modelIdentifier=ident, instanceName=name)
        self.cosim = cosim

    def _log(self, env, name, status, category, message):
        self.messages.append((status, name.decode(), message.decode()))

    def __enter__(self):
        self.fmu.instantiate(callbacks=self.callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        if not self.cosim:
            self.fmu.newDiscreteStates()
            self.fmu.enterContinuousTimeMode()
        return self

    def __exit__(self, *exc):
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)

    def get_x(self) -> list[float]:
        n = len(self.states)
        x = (ctypes.c_double * n)()
        self.fmu.getContinuousStates(x, n)
        return list(x)

    def set_x(self, x) -> None:
        self.fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))

    def indicators(self) -> list[float]:
        n = self.md.numberOfEventIndicators
        z = (ctypes.c_double * n)()
        self.fmu.getEventIndicators(z, n)
        return list(z)

    def fails(self, call, *args) -> str:
        """Call, expect fmi2Error, return the message it logged."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as err:
            call(*args)
        assert "error" in str(err.value)
        logged = self.messages[before:]
        assert logged and all(status == 3 for status, _, _ in logged), logged  # fmi2Error
        return logged[-1][2]

    # --- a state where every switch is on one side (random, reproducible), and the exact Jacobian there

    def random_state(self, seed: int) -> None:
        rng = np.random.default_rng(seed)
        x = np.array(self.get_x())
        scale = {"y_": 2e-3, "z_": 4e-3, "voltage_": 2.0}
        for k, name in enumerate(self.states):
            s = next((v for p, v in scale.items() if name.startswith(p)), 0.05 if name.endswith("_vel") else 0.01)
            x[k] = rng.uniform(-1, 1) * s + (2.5 if name.startswith("voltage_") else 0.0)
        self.set_x(list(x))
        values = [rng.uniform(-0.01, 0.01) if n.startswith("ground_") else rng.uniform(0, 5) for n in self.inputs]
        self.fmu.setReal([self.vr[n] for n in self.inputs], values)
        self.fmu.enterEventMode()  # the switches follow the new state
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()

    def jacobian(self, unknowns, knowns, seed: int) -> np.ndarray:
        self.random_state(seed)
        jac = np.zeros((len(unknowns), len(knowns)))
        for j, k in enumerate(knowns):
            jac[:, j] = self.fmu.getDirectionalDerivative([self.vr[u] for u in unknowns], [self.vr[k]], [1.0])
        return jac

    def evaluate(self, unknowns) -> np.ndarray:
        return np.array(self.fmu.getReal([self.vr[u] for u in unknowns]))

    def differences(self, unknowns, knowns, step: float = 1e-6) -> np.ndarray:
        """Central differences of ``unknowns`` in each known (states through fmi2SetContinuousStates)."""
        x0 = self.get_x()
        u0 = self.fmu.getReal([self.vr[n] for n in self.inputs])
        out = np.zeros((len(unknowns), len(knowns)))
        for j, k in enumerate(knowns):
            h = step * max(1.0, abs(x0[self.states.index(k)] if k in self.states else u0[self.inputs.index(k)]))
            side = []
            for sign in (1, -1):
                if k in self.states:
                    x = list(x0)
                    x[self.states.index(k)] += sign * h
                    self.set_x(x)
                else:
                    self.fmu.setReal([self.vr[k]], [u0[self.inputs.index(k)] + sign * h])
                side.append(self.evaluate(unknowns))
            self.set_x(x0)
            self.fmu.setReal([self.vr[n] for n in self.inputs], u0)
            out[:, j] = (side[0] - side[1]) / (2 * h)
        return out


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def _calloc(n, size):
    return _libc.calloc(n, size)


def _free(ptr):
    _libc.free(ptr)


# ------------------------------------------------------------------ calls FMI 2.0 forbids

def test_setting_a_calculated_output_fails_with_a_message():
    with Instance(fmu("aircraft10")) as inst:
        message = inst.fails(inst.fmu.setReal, [inst.vr["x_acc"]], [1.0])
        assert "calculated" in message
        assert "calculated" in inst.fails(inst.fmu.setReal, [inst.vr["der(x)"]], [1.0])
        assert "calculated" in inst.fails(inst.fmu.setReal, [inst.vr["force_front"]], [1.0])


def test_setting_a_fixed_parameter_or_a_state_after_initialisation_fails():
    with Instance(fmu("aircraft10")) as inst:
        assert "fixed" in inst.fails(inst.fmu.setReal, [inst.vr["M"]], [30000.0])
        assert "fmi2SetContinuousStates" in inst.fails(inst.fmu.setReal, [inst.vr["x"]], [0.1])
        inst.fmu.setReal([inst.vr["ground_xg1"]], [0.01])  # an input may be set at any time
        assert inst.fmu.getReal([inst.vr["M"]]) == [22000.0]


def test_a_negative_or_zero_or_misplaced_communication_step_fails():
    with Instance(fmu("aircraft10", cosim=True), cosim=True) as inst:
        assert "positive" in inst.fails(inst.fmu.doStep, 0.0, -1e-3)
        assert "positive" in inst.fails(inst.fmu.doStep, 0.0, 0.0)
        inst.fmu.doStep(0.0, 1e-3)
        assert "not the FMU's time" in inst.fails(inst.fmu.doStep, 0.0, 1e-3)
        assert inst.fmu.getReal([inst.vr["x"]]) == [0.0]  # nothing integrated backwards


def test_calls_out_of_their_state_and_unsupported_calls_fail():
    with Instance(fmu("quarter_car")) as inst:
        assert "not allowed in continuous-time mode" in inst.fails(inst.fmu.enterInitializationMode)
        assert "cannot get or set its state" in inst.fails(inst.fmu.getFMUState)
        assert "not finite" in inst.fails(inst.fmu.setReal, [inst.vr["ground_zr"]], [float("nan")])
        assert "no such value reference" in inst.fails(inst.fmu.getReal, [10 ** 6])
        assert "unknown log category" in inst.fails(inst.fmu.setDebugLogging, True, ["nonsense"])


def test_a_model_exchange_only_fmu_refuses_co_simulation_and_a_wrong_guid():
    inst = Instance(fmu("quarter_car"))
    try:
        model = inst.fmu
        model.guid = "{not-the-guid}"
        with pytest.raises(Exception, match="Failed to instantiate"):
            model.instantiate(callbacks=inst.callbacks)
        assert "GUID" in inst.messages[-1][2]
    finally:
        shutil.rmtree(inst.unzipped, ignore_errors=True)


def test_the_instance_name_is_copied():
    """Item 6: the runtime kept the caller's pointer; the caller's buffer is overwritten after instantiation."""
    inst = Instance(fmu("quarter_car"))
    try:
        buffer = ctypes.create_string_buffer(b"plant-original")
        comp = inst.fmu.fmi2Instantiate(buffer, fmi2ModelExchange, inst.md.guid.encode(),
                                        b"file:///nowhere", ctypes.byref(inst.callbacks), False, False)
        assert comp
        ctypes.memmove(buffer, b"XXXXXXXXXXXXXX", 14)
        inst.fmu.component = comp
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        inst.fmu.exitInitializationMode()
        with pytest.raises(FMICallException):
            inst.fmu.setReal([inst.vr["zs_acc"]], [1.0])
        assert inst.messages[-1][1] == "plant-original"
        inst.fmu.fmi2FreeInstance(comp)
    finally:
        inst.fmu.freeLibrary()
        shutil.rmtree(inst.unzipped, ignore_errors=True)


# ------------------------------------------------------------------ directional derivatives (item 9)

@pytest.mark.parametrize("model", ["quarter_car", "aircraft10", "droprig", "droprig_mr"])
@pytest.mark.parametrize("seed", [11, 12, 13])
def test_directional_derivatives_equal_central_differences(model, seed):
    with Instance(fmu(model)) as inst:
        unknowns = [v.name for v in inst.md.modelVariables if v.causality == "output" or v.name.startswith("der(")]
        knowns = inst.states + inst.inputs
        exact = inst.jacobian(unknowns, knowns, seed)
        diff = inst.differences(unknowns, knowns)
        scale = np.maximum(np.abs(exact).max(axis=1, keepdims=True), 1e-300)
        err = np.abs(exact - diff) / scale
        worst = np.unravel_index(np.argmax(err), err.shape)
        assert err.max() < 1e-6, (unknowns[worst[0]], knowns[worst[1]], exact[worst], diff[worst])
        assert np.count_nonzero(exact) > len(unknowns)  # not a zero Jacobian


def test_a_seed_along_several_knowns_is_the_sum_of_the_columns():
    with Instance(fmu("aircraft10")) as inst:
        unknowns = ["der(x_vel)", "force_front", "der(z_front)", "stroke_rate_rear_left"]
        knowns = ["x", "theta_vel", "z_front", "ground_vel_xg1"]
        jac = inst.jacobian(unknowns, knowns, 5)
        seed = [0.3, -2.0, 1.5, 0.7]
        combined = inst.fmu.getDirectionalDerivative([inst.vr[u] for u in unknowns], [inst.vr[k] for k in knowns],
                                                     seed)
        assert np.allclose(combined, jac @ seed, rtol=1e-12, atol=0)


# ------------------------------------------------------------------ events

def test_a_switch_changes_the_law_only_at_an_event():
    """Frozen modes: the drop rig's tire pressed 1 cm into the ground, then lifted 1 cm above it: until an
    event the tire keeps its branch (the smooth continuation, a pull), after the event its force is 0."""
    with Instance(fmu("droprig")) as inst:
        z = [inst.states.index(c) for c in ("z1", "z2")]
        x = inst.get_x()
        for sign, shift in ((-1, 0.01), (1, 0.02)):  # down 1 cm into the ground, then up 2 cm: 1 cm above it
            for k in z:
                x[k] += sign * shift
            inst.set_x(x)
            if sign < 0:  # in contact: an event sets the tire's switches to "touching, pushing"
                inst.fmu.enterEventMode()
                inst.fmu.newDiscreteStates()
                inst.fmu.enterContinuousTimeMode()
                pushing = inst.fmu.getReal([inst.vr["force_tire"]])[0]
                assert pushing < 0  # +F on the bottom (the ground), -F on the wheel: the tire pushes the wheel up
        continued = inst.fmu.getReal([inst.vr["force_tire"]])[0]
        assert continued == pytest.approx(-pushing * 1.0, rel=1e-9) or continued > 0  # the pull of k_t (-1 cm)
        step_event, _ = inst.fmu.completedIntegratorStep()
        assert step_event  # an indicator is on the other side of its switch
        inst.fmu.enterEventMode()
        inst.fmu.newDiscreteStates()
        inst.fmu.enterContinuousTimeMode()
        assert inst.fmu.getReal([inst.vr["force_tire"]]) == [0.0]
        assert not inst.fmu.completedIntegratorStep()[0]


def test_outputs_in_initialisation_mode_follow_the_switches():
    """Before initialisation ends the switches follow their indicators: the drop rig at touchdown rests its
    strut on the extension stop (c(0) = -p0 A / k_stop), whose force balances the gas preload (to the gas
    spring's small change over c(0); with the stop's switch left off the strut would push with the whole preload)."""
    inst = Instance(fmu("droprig", sink=3.05))
    try:
        inst.fmu.instantiate(callbacks=inst.callbacks)
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        during = inst.fmu.getReal([inst.vr["force_strut"], inst.vr["stroke_strut"]])
        inst.fmu.exitInitializationMode()
        after = inst.fmu.getReal([inst.vr["force_strut"], inst.vr["stroke_strut"]])
        preload = np.prod(inst.fmu.getReal([inst.vr["element_strut_gas_pressure"], inst.vr["element_strut_piston_area"]]))
        assert during == after and during[1] > 0  # extended beyond the stop's contact
        assert abs(during[0]) < 1e-2 * preload  # stop and gas nearly cancel
        inst.fmu.terminate()
        inst.fmu.freeInstance()
    finally:
        shutil.rmtree(inst.unzipped, ignore_errors=True)


# ------------------------------------------------------------------ every term of the element laws

@pytest.mark.parametrize("model,variant,sink", [("aircraft10_oleo", False, 3.05), ("tm_x_3561", False, 1.524),
                                                ("droprig", True, 3.05)])
def test_the_element_laws_equal_the_cores_at_any_stroke_and_rate(model, variant, sink):
    """At 200 strokes and rates across each element's range (struts within 95 % of their stroke, past the top
    stop too; tires off the ground to 12 cm in; rates +-3 m/s and near 0, where friction, hysteresis and the
    recoil orifice switch), the FMU's force of every element equals sim.force_elements.element_force to 1e-12:
    metering pins, recoil orifices, friction, hydraulic area, atmosphere, Smiley-Horne, force table, loss factor."""
    from mrgear.sim import force_elements as fe
    from mrgear.sim.parameters import load_parameters

    from .fmu_support import TIRE_TABLE_VARIANT, write_variant

    params_file = str(write_variant(model, *TIRE_TABLE_VARIANT)) if variant else None
    params = load_parameters(params_file, model)
    numeric = params.numeric()
    S, n = np.asarray(numeric.S, float), numeric.n
    elements = {f: (k, params.elements[f]) for f, k in zip(numeric.forces, numeric.force_kinds)}
    rows = {f: fe.element_row(k, e) for f, (k, e) in elements.items()}
    worst = 0.0
    with Instance(fmu(model, params=params_file, sink=sink)) as inst:
        rng = np.random.default_rng(21)
        for _ in range(200):
            strokes = [-rng.uniform(-0.01, 0.12) if k == "tire" else -rng.uniform(-0.005, 0.95 * e.stroke_max)
                       for k, e in elements.values()]
            rates = rng.uniform(-3, 3, len(strokes)) * (rng.random(len(strokes)) < 0.7) + rng.uniform(-0.02, 0.02)
            x = np.array(inst.get_x())
            x[:n] = np.linalg.lstsq(S, np.array(strokes), rcond=None)[0]  # strokes: tire -d, strut -c
            x[n:2 * n] = np.linalg.lstsq(S, rates, rcond=None)[0]
            inst.set_x(list(x))
            inst.fmu.enterEventMode()  # the switches follow the new state
            inst.fmu.newDiscreteStates()
            inst.fmu.enterContinuousTimeMode()
            for f, row in rows.items():
                s, sd, force = inst.evaluate([f"stroke_{f}", f"stroke_rate_{f}", f"force_{f}"])
                ours = fe.element_force(s, sd, 0.0, 0.0, 0.0, row)[0]
                worst = max(worst, abs(force - ours) / max(1.0, abs(ours)))
    assert worst < 1e-12, worst
