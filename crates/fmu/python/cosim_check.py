"""Couples the vehicle FMU and the controller FMU in FMPy and compares the result with the
native closed loop (`multiaxle simulate ... --controller edrive`).

The master is a fixed-step loop at the controller's period h: at each communication point t
it reads the vehicle's outputs, sets every controller input from the vehicle output of the
same name, reads the controller's torque commands (a sample due at t uses the inputs set at
t: direct feedthrough), sets them as the vehicle's torque inputs, and steps both FMUs from t
to t + h. That is the native loop's order (the controller samples the plant at t, its torques
act over [t, t + h]), so the comparison can be exact.

Also checks, through FMPy's real logger callback, that a bad call returns fmi2Error with a
message and no crash, and that fmi2GetFMUstate/fmi2SetFMUstate replay a step bit for bit.

Usage: cosim_check.py VEHICLE.fmu CONTROLLER.fmu NATIVE_TIMESERIES.csv
"""

import csv
import math
import shutil
import sys
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
)
from fmpy.fmi1 import FMICallException
from fmpy.logging import addLoggerProxy

# The target for the yaw rate against the native run [rad/s].
YAW_RATE_TOLERANCE = 1e-6
# The channels of the built-in controller's last sample: the vehicle FMU shows them at t
# before its period at t runs, the native row after (see docs/fmu.md); they are compared one
# sample later.
CONTROL_CHANNELS = {"yaw_rate_ref_radps", "beta_ref_rad", "mz_nm", "mz_ff_nm", "mz_fb_nm", "weight_a"}

MESSAGES = []


def logger(env, instance, status, category, message):
    MESSAGES.append((instance.decode(), status, category.decode(), message.decode()))


def callbacks():
    from ctypes import CDLL, c_void_p
    from ctypes.util import find_library

    libc = CDLL(find_library("c"))
    libc.calloc.restype = c_void_p
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(libc.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(libc.free)
    # The FMU's logger is variadic ("%s", message); the proxy formats it for Python.
    addLoggerProxy(byref(cb))
    return cb


class Fmu:
    def __init__(self, path, name, cb):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=cb)
        self.vars = {v.name: v for v in self.md.modelVariables}

    def free(self):
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def names(self, causality):
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def start(self, stop_time):
        self.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()


def read_native(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    return header, [[float(x) for x in r] for r in rows[1:]]


def cosimulate(veh, ctl, stop_time, h):
    """The master loop; returns the vehicle's output rows at every communication point."""
    veh_outputs = veh.names("output")
    ctl_inputs = ctl.names("input")
    missing = [n for n in ctl_inputs if n not in veh.vars]
    assert not missing, f"controller inputs without a vehicle output of that name: {missing}"
    torque_names = veh.names("input")[1:]  # after delta1_command_rad
    assert all(n in ctl.vars for n in torque_names), torque_names
    out_vr, in_vr = veh.vr(veh_outputs), ctl.vr(ctl_inputs)
    feed = [veh_outputs.index(n) for n in ctl_inputs]
    tq_ctl, tq_veh = ctl.vr(torque_names), veh.vr(torque_names)
    rows = []
    steps = round(stop_time / h)
    for k in range(steps + 1):
        t = k * h
        y = veh.slave.getReal(out_vr)
        rows.append([t] + list(y))
        if k == steps:
            break
        ctl.slave.setReal(in_vr, [y[i] for i in feed])
        veh.slave.setReal(tq_veh, ctl.slave.getReal(tq_ctl))
        ctl.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        veh.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    return ["t_s"] + veh_outputs, rows


def compare(header, native, cosim_header, cosim):
    """Max |difference| per native column; control channels against the next native row."""
    assert len(native) == len(cosim), (len(native), len(cosim))
    worst = {}
    for j, name in enumerate(header):
        if name not in cosim_header:
            continue
        c = cosim_header.index(name)
        lag = 1 if name in CONTROL_CHANNELS else 0
        d = 0.0
        # The period that reaches the end runs the final sample itself: no lag in the last row.
        last = len(native) - 1
        pairs = [(k, k + lag) for k in range(max(last - lag, 0))] + [(last, last)]
        for k, kc in pairs:
            a, b = native[k][j], cosim[kc][c]
            if name == "t_s":
                b = cosim[k][c]
            d = max(d, abs(a - b)) if not (math.isnan(a) and math.isnan(b)) else d
        worst[name] = d
    return worst


def check_errors_are_logged(path, cb):
    """A bad step returns fmi2Error with a logged message; the process goes on."""
    veh = Fmu(path, "bad-step", cb)
    veh.start(1.0)
    MESSAGES.clear()
    try:
        veh.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.003)
        raise AssertionError("a 3 ms step on a 10 ms vehicle FMU was accepted")
    except FMICallException as e:
        assert e.status == 3, e.status  # fmi2Error
    assert any("whole controller periods" in m for (_, s, _, m) in MESSAGES if s == 3), MESSAGES
    veh.free()


def check_state_replay(path, cb, h):
    """fmi2SetFMUstate brings the vehicle back; the replayed step is bit-identical."""
    veh = Fmu(path, "state", cb)
    veh.start(2.0)
    yaw = veh.vr(["yaw_rate_radps"])
    for k in range(50):
        veh.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    state = veh.slave.getFMUstate()
    veh.slave.doStep(currentCommunicationPoint=50 * h, communicationStepSize=h)
    first = veh.slave.getReal(yaw)[0]
    veh.slave.setFMUstate(state)
    veh.slave.doStep(currentCommunicationPoint=50 * h, communicationStepSize=h)
    again = veh.slave.getReal(yaw)[0]
    veh.slave.freeFMUstate(state)
    assert first == again and first != 0.0, (first, again)
    veh.free()


def main(argv):
    if len(argv) != 4:
        print(__doc__)
        return 2
    vehicle_path, controller_path, native_path = argv[1:]
    cb = callbacks()
    header, native = read_native(native_path)
    stop_time = native[-1][0]
    veh = Fmu(vehicle_path, "vehicle", cb)
    ctl = Fmu(controller_path, "controller", cb)
    h = float(veh.md.defaultExperiment.stepSize)
    assert h == float(ctl.md.defaultExperiment.stepSize), "the two FMUs have different periods"
    veh.start(stop_time)
    ctl.start(stop_time)
    cosim_header, cosim = cosimulate(veh, ctl, stop_time, h)
    veh.slave.terminate()
    ctl.slave.terminate()
    veh.free()
    ctl.free()
    worst = compare(header, native, cosim_header, cosim)
    exact = [n for n, d in worst.items() if d == 0.0]
    inexact = {n: d for n, d in worst.items() if d != 0.0}
    yaw = worst["yaw_rate_radps"]
    print(f"co-simulation: {len(cosim)} communication points at h = {h} s over {stop_time} s")
    print(f"yaw rate: max |FMU - native| = {yaw:.3e} rad/s (tolerance {YAW_RATE_TOLERANCE:.0e})")
    print(f"columns identical to the native run: {len(exact)} of {len(worst)}")
    for n, d in sorted(inexact.items()):
        print(f"  differs: {n}: max |diff| = {d:.3e}")
    results = {
        "yaw rate within tolerance": yaw <= YAW_RATE_TOLERANCE,
        "every compared column within 1e-6 (relative to 1)": all(
            d <= 1e-6 * (1 + max(abs(r[header.index(n)]) for r in native)) for n, d in worst.items()
        ),
    }
    for name, check in [("errors logged", check_errors_are_logged), ("state replay", check_state_replay)]:
        try:
            if check is check_state_replay:
                check(vehicle_path, cb, h)
            else:
                check(vehicle_path, cb)
            results[name] = True
        except AssertionError as e:
            print(f"  {name}: {e}")
            results[name] = False
    for name, ok in results.items():
        print(f"{'ok' if ok else 'FAILED'}: {name}")
    failed = sum(not ok for ok in results.values())
    print(f"{len(results) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
