"""The FMI 2.0 Co-Simulation FMU (``simmodheli fmu``), imported by FMPy as a tool would.

FMPy validates it; a cyclic doublet run by ``fmpy.simulate_fmu`` equals
``simmodheli.Simulator``; instances in one process are independent; reset, save and
restore work; a bad parameter and a CVODE failure are reported through the logger, not by
a crash; the binary needs nothing beyond glibc and libm.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2LastSuccessfulTime,
                       fmi2Terminated)
from fmpy import calloc, free
from fmpy.validation import validate_fmu

import simmodheli as smh
from simmodheli import cli
from simmodheli.interop import fmu as smh_fmu

DT = 0.02
STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z", "beta0", "beta1c", "beta1s",
          "beta0_dot", "beta1c_dot", "beta1s_dot", "beta1c_flybar", "beta1s_flybar", "beta1c_flybar_dot",
          "beta1s_flybar_dot")


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    return smh_fmu.build_fmu(tmp_path_factory.mktemp("fmu") / "xtreme.fmu", "xtreme")


@pytest.fixture(scope="module")
def unzipped(fmu_path, tmp_path_factory):
    return fmpy.extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("unzipped")))


@pytest.fixture(scope="module")
def md(fmu_path):
    return fmpy.read_model_description(str(fmu_path))


def _vr(md, name):
    return {v.name: v.valueReference for v in md.modelVariables}[name]


class Log:
    """An FMI logger collecting (status, message). Without FMPy's formatting proxy, which
    keeps the last Python logger in a global (a logger freed later would crash the next
    FMU that logs through FMPy's default callbacks): the FMU passes each message as the
    format itself, with '%' doubled."""

    def __init__(self):
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def _log(self, component, instance, status, category, message):
        self.messages.append((status, message.decode().replace("%%", "%")))

    def text(self):
        return "\n".join(m for _, m in self.messages)


def _slave(md, unzipped, name, log=None):
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate(callbacks=None if log is None else log.callbacks)
    return s


def _doublet(trim_u, k):
    """A cyclic doublet in theta1s about the trim: +1 deg for 0.5 s, -1 deg for 0.5 s."""
    u = np.array(trim_u, dtype=float)
    u[2] += np.radians(1.0) * (1.0 if 25 <= k < 50 else -1.0 if 50 <= k < 75 else 0.0)
    return u


def test_fmpy_validates_the_fmu(fmu_path, md):
    assert validate_fmu(str(fmu_path)) == []
    assert md.fmiVersion == "2.0" and md.coSimulation is not None and md.modelExchange is None
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
    assert {"modelDescription.xml", "binaries/linux64/SimModHeli.so", "resources/start_values.txt",
            "resources/parameters.toml", "documentation/licenses.txt"} <= names


def test_model_description_comes_from_the_parameter_table(md):
    """Every airframe parameter, with the preset's value as start and the table's value
    reference; every state an output; the inputs' start values are the trim's."""
    p = smh.load_preset("xtreme")
    variables = {v.name: v for v in md.modelVariables}
    table = {v["name"]: v for v in smh_fmu.variables()}
    for key in smh.parameters.KEYS:
        v = variables[key]
        assert (v.causality, v.variability) == ("parameter", "tunable")
        assert v.valueReference == table[key]["value_reference"]
        assert float(v.start) == pytest.approx(p[key], rel=0, abs=0)
        # min/max: the physical range of the parameter table (an open end as given)
        r = smh.parameters.RANGES[key]
        assert (float(v.min), float(v.max)) == (r.min, r.max)
    for s in STATES:
        assert variables[s].causality == "output"
        assert variables[s + "_0"].causality == "parameter"
    trim = smh.Helicopter(p).trim(0.0)
    for i, name in enumerate(("theta0", "theta1c", "theta1s", "theta0t")):
        assert variables[name].causality == "input"
        assert float(variables[name].start) == pytest.approx(trim.u[i], abs=1e-12)
    # The start values the binary reads are those of the XML, value by value.
    text = (smh_fmu.describe("xtreme")[1])
    for line in text.splitlines():
        if line[:1].isdigit():
            ref, value, name = line.split()
            assert variables[name].valueReference == int(ref)
            start = variables[name].start
            if variables[name].type == "Boolean":
                assert float(value) == float(start in (True, "true"))
            else:
                assert float(value) == float(start)


def test_simulate_fmu_doublet_matches_the_simulator(fmu_path, md):
    heli = smh.Helicopter(smh.load_preset("xtreme"))
    trim = heli.trim(0.0)
    n = 150
    t = np.arange(n + 1) * DT
    # Steps at sample times, as FMPy takes them: the value after the event from that point on.
    rows = []
    for k in range(n + 1):
        u = _doublet(trim.u, k)
        if k > 0 and not np.array_equal(u, _doublet(trim.u, k - 1)):
            rows.append((t[k], *_doublet(trim.u, k - 1)))
        rows.append((t[k], *u))
    signals = np.array(rows, dtype=[("time", float), ("theta0", float), ("theta1c", float), ("theta1s", float),
                                    ("theta0t", float)])
    res = fmpy.simulate_fmu(str(fmu_path), stop_time=n * DT, output_interval=DT, input=signals,
                            output=list(STATES))
    # The same communication points as FMPy's (k * DT, so steps of t[k + 1] - t[k]): CVODE
    # then takes the same steps, and the results agree to rounding.
    sim = smh.Simulator(heli, trim.x, rtol=1e-6, atol=1e-8)
    ref = [np.array(trim.x)]
    for k in range(n):
        ref.append(sim.step(_doublet(trim.u, k), t[k + 1] - t[k]))
    ref = np.array(ref)
    assert np.allclose(res["time"], t)
    got = np.column_stack([res[s] for s in STATES])
    assert np.abs(got - ref).max() < 1e-6
    assert np.abs(ref[:, STATES.index("q")]).max() > 0.05  # the doublet moved it


def test_two_instances_are_independent_and_reset_works(md, unzipped):
    vr_th, vr_q, vr_trim = _vr(md, "theta1s"), _vr(md, "q"), _vr(md, "trim_theta1s")

    def run(slaves, steps=40):
        for s in slaves:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
        u0 = slaves[0].getReal([vr_trim])[0]
        q = []
        for k in range(steps):
            for j, s in enumerate(slaves):
                s.setReal([vr_th], [u0 + (0.01 if j == 0 and k >= 10 else -0.02 * j)])
                s.doStep(k * DT, DT)
            q.append([s.getReal([vr_q])[0] for s in slaves])
        return np.array(q)

    alone = _slave(md, unzipped, "alone")
    a, b = _slave(md, unzipped, "a"), _slave(md, unzipped, "b")
    try:
        q1 = run([alone])[:, 0]
        q2 = run([a, b])
        assert np.array_equal(q2[:, 0], q1)  # bit for bit
        assert not np.allclose(q2[:, 1], q1)
        alone.reset()
        assert np.array_equal(run([alone])[:, 0], q1)
    finally:
        for s in (alone, a, b):
            s.terminate()
            s.freeInstance()


def test_bad_parameter_is_an_error_naming_it(md, unzipped):
    log = Log()
    s = _slave(md, unzipped, "bad", log)
    try:
        s.setReal([_vr(md, "mass")], [-1.0])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        with pytest.raises(FMICallException) as e:
            s.exitInitializationMode()
        assert "fmi2ExitInitializationMode" in str(e.value) and "error" in str(e.value)
        assert "mass = -1.0 is invalid" in log.text()
        s.reset()  # the instance is usable again, at the XML's start values
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(0.0, DT)
        assert abs(s.getReal([_vr(md, "w")])[0]) < 1e-3  # the hover trim holds
    finally:
        s.freeInstance()


def test_solver_failure_is_discarded_with_cvode_message(fmu_path, md, unzipped):
    log = Log()
    s = _slave(md, unzipped, "failing", log)
    try:
        s.setInteger([_vr(md, "max_steps")], [1])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        state = s.getFMUstate()
        with pytest.raises(FMICallException) as e:
            s.doStep(0.0, 1.0)
        assert "discard" in str(e.value)
        assert "CVODE" in log.text() and "CV_TOO_MUCH_WORK" in log.text()
        assert s.getBooleanStatus(fmi2Terminated)
        # Left at the start of the failed step (the end of the last completed one), not
        # mid-step: outputs and time agree with each other.
        assert s.getRealStatus(fmi2LastSuccessfulTime) == 0.0
        assert s.getReal([_vr(md, "time")])[0] == 0.0
        assert "failed in " in log.text() and " at t = " in log.text()  # where CVODE stopped
        s.setFMUstate(state)  # restoring the saved state lets the master retry (with smaller steps)
        assert s.getReal([_vr(md, "time")])[0] == 0.0
        s.freeFMUstate(state)
    finally:
        s.freeInstance()
    # simulate_fmu stops at the failure and returns what was computed, without a crash.
    res = fmpy.simulate_fmu(str(fmu_path), stop_time=1.0, output_interval=0.5, start_values={"max_steps": 1},
                            output=["u"])
    assert res["time"][-1] < 1.0


def test_state_save_restore_and_serialize(md, unzipped):
    s = _slave(md, unzipped, "state")
    vr_th, vr_theta = _vr(md, "theta1s"), _vr(md, "theta")
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        u0 = s.getReal([_vr(md, "trim_theta1s")])[0]

        def steps(k0, k1):
            for k in range(k0, k1):
                s.setReal([vr_th], [u0 + 0.002 * np.sin(k)])  # a new input every step
                s.doStep(k * DT, DT)
            return s.getReal([vr_theta])[0]

        steps(0, 20)
        state = s.getFMUstate()
        data = s.serializeFMUstate(state)
        end = steps(20, 40)
        s.setFMUstate(state)
        assert steps(20, 40) == end
        restored = s.deSerializeFMUstate(data)
        s.setFMUstate(restored)
        assert steps(20, 40) == end
        s.freeFMUstate(state)
        s.freeFMUstate(restored)
    finally:
        s.freeInstance()


def test_binary_needs_only_glibc_and_libm():
    binary = str(smh_fmu.binary_path())
    nm = shutil.which("nm")
    assert nm, "binutils' nm is needed"
    undefined = subprocess.run([nm, "-D", "--undefined-only", binary], check=True, capture_output=True,
                               text=True).stdout.split("\n")
    for line in filter(None, undefined):
        kind, symbol = line.split()[-2:]
        # Versioned glibc symbols, or weak references a process may leave unresolved.
        assert re.search(r"@GLIBC_\d", symbol) or kind in ("w", "v"), line
    defined = subprocess.run([nm, "-D", "--defined-only", binary], check=True, capture_output=True,
                             text=True).stdout.split("\n")
    exported = [line.split()[-1] for line in filter(None, defined) if line.split()[-2] in "TtDdBbRrWwVvi"]
    assert exported and all(s.startswith("fmi2") for s in exported), exported
    ldd = subprocess.run(["ldd", binary], check=True, capture_output=True, text=True).stdout
    for line in filter(None, ldd.splitlines()):
        lib = line.split()[0]
        assert re.match(r"(linux-vdso\.so|libc\.so|libm\.so|/lib64/ld-linux|ld-linux)", lib), line


def test_cli_writes_an_fmu_for_a_preset_and_options(tmp_path, capsys):
    out = tmp_path / "xcell.fmu"
    assert cli.main(["fmu", "--preset", "xcell60", "--flapping", "quasi_steady", "--flybar", "none",
                     "--trim-speed", "5", "--set", "rtol=1e-7", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    md = fmpy.read_model_description(str(out))
    v = {x.name: x for x in md.modelVariables}
    assert float(v["mass"].start) == smh.load_preset("xcell60").mass
    assert int(v["flapping"].start) == 2 and int(v["flybar"].start) == 3
    assert float(v["rtol"].start) == 1e-7 and float(v["trim_speed"].start) == 5.0
    # With quasi-steady flapping the flapping outputs are the quasi-steady values.
    res = fmpy.simulate_fmu(str(out), stop_time=0.1, output_interval=0.05, output=["u", "beta1c", "beta0_dot"])
    assert res["u"][-1] == pytest.approx(5.0, abs=0.01)
    assert abs(res["beta1c"][0]) > 1e-4 and res["beta0_dot"][0] == 0.0
    # Bad input: a clear error and exit code 2, no traceback.
    assert cli.main(["fmu", "--preset", "nosuch", "--out", str(tmp_path / "x.fmu")]) == 2
    assert "nosuch" in capsys.readouterr().err
    assert cli.main(["fmu", "--set", "mass=-1", "--out", str(tmp_path / "y.fmu")]) == 2
    assert "mass = -1.0 is invalid" in capsys.readouterr().err
    assert not (tmp_path / "y.fmu").exists()


def test_tunable_parameter_takes_effect_at_the_next_step(md, unzipped):
    s = _slave(md, unzipped, "tuned")
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(0.0, DT)
        s.setReal([_vr(md, "mass")], [smh.load_preset("xtreme").mass * 1.2])
        for k in range(1, 11):
            s.doStep(k * DT, DT)
        assert s.getReal([_vr(md, "w")])[0] > 0.05  # 20 % heavier than the trim: it sinks
        with pytest.raises(FMICallException):
            s.setReal([_vr(md, "rtol")], [1e-9])  # fixed after initialisation
    finally:
        s.freeInstance()


def test_xml_is_well_formed_with_units(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    units = {u.get("name") for u in root.iter("Unit")}
    used = {r.get("unit") for r in root.iter("Real") if r.get("unit")}
    assert used <= units and {"kg", "kg.m2", "N.m", "rad/s"} <= units


def test_relative_inputs_hold_the_trim_the_tool_asks_for(tmp_path):
    """With inputs relative to the trim, an FMU with nothing connected flies the trim of
    the trim parameters set in the tool, not those it was written with."""
    path = smh_fmu.build_fmu(tmp_path / "rel.fmu", "xtreme", inputs_relative_to_trim=True)
    md = fmpy.read_model_description(str(path))
    assert all(float(v.start) == 0.0 for v in md.modelVariables if v.causality == "input")
    res = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=0.1,
                            start_values={"trim_speed": 8.0}, output=["u", "w", "q", "trim_theta1s"])
    trim = smh.Helicopter(smh.load_preset("xtreme")).trim(8.0)
    assert res["trim_theta1s"][-1] == pytest.approx(trim.u[2], abs=1e-9)
    assert np.abs(res["q"]).max() < 1e-4 and res["u"][-1] == pytest.approx(res["u"][0], abs=1e-3)


def test_every_model_option_is_an_fmu_parameter(tmp_path, capsys):
    """Every option of the model (the table MODEL_OPTIONS) is a parameter of the FMU, with its
    start value; a governed rotor on the ground model with RC servos, trimmed 3 m up, flies
    as the Python model does; a bad option value is refused by name."""
    from simmodheli._tables import MODEL_OPTIONS

    path = smh_fmu.build_fmu(tmp_path / "all.fmu", "xcell60", rotor_speed="governed", ground=True,
                             servos="rc_standard", trim_altitude=3.0)
    md = fmpy.read_model_description(str(path))
    v = {x.name: x for x in md.modelVariables}
    for option in MODEL_OPTIONS:
        assert v[option["name"]].causality == "parameter", option["name"]
    assert int(v["rotor_speed"].start) == 2 and v["ground"].start in ("true", True, "1")
    assert v["omega"].unit == "rad/s" and v["theta0_servo"].causality == "output"
    heli = smh.Helicopter(smh.load_preset("xcell60"), rotor_speed="governed", ground=True, servos="rc_standard")
    assert float(v["servo_rate_limit"].start) == heli.params.servo_rate_limit  # rc_standard's numbers
    tp = heli.trim(altitude=3.0)
    res = fmpy.simulate_fmu(str(path), stop_time=0.5, output_interval=0.1, output=["omega", "theta0_servo", "z"])
    assert res["omega"][-1] == pytest.approx(tp.x[heli.state_names.index("omega")], rel=1e-6)
    assert res["theta0_servo"][-1] == pytest.approx(tp.u[0], abs=1e-6)
    assert res["z"][-1] == pytest.approx(-3.0, abs=1e-3)
    with pytest.raises(ValueError, match="rotor_speed = 'fast'"):
        smh_fmu.build_fmu(tmp_path / "bad.fmu", rotor_speed="fast")
    with pytest.raises(ValueError, match="ground = 'yes'"):
        smh_fmu.build_fmu(tmp_path / "bad.fmu", ground="yes")
    assert not (tmp_path / "bad.fmu").exists()
    # The command line: the same options.
    out = tmp_path / "cli.fmu"
    assert cli.main(["fmu", "--rotor-speed", "throttle", "--servos", "rc_standard", "--out", str(out)]) == 0
    assert "rotor_speed throttle" in capsys.readouterr().out
    v = {x.name: x for x in fmpy.read_model_description(str(out)).modelVariables}
    assert int(v["rotor_speed"].start) == 3 and 0 < float(v["throttle"].start) < 1  # the trim's throttle


def test_inputs_that_do_not_hold_the_trim_are_logged_as_warnings(md, unzipped):
    """A tool that changes the mass (the FMU re-trims, its inputs keep the written trim) or
    sets inputs_relative_to_trim on an FMU written with absolute inputs gets an fmi2Warning
    at fmi2ExitInitializationMode, through the FMI logger, naming what to do; as written,
    nothing is logged as a warning."""
    cases = {"as written": ({}, None), "heavier": ({"mass": 9.5}, "it will fly off the trim"),
             "relative": ({"inputs_relative_to_trim": True}, "twice the trim")}
    for name, (changes, needle) in cases.items():
        log = Log()
        s = _slave(md, unzipped, name, log)
        try:
            for key, value in changes.items():
                if isinstance(value, bool):
                    s.setBoolean([_vr(md, key)], [value])
                else:
                    s.setReal([_vr(md, key)], [value])
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()  # a warning is not an error: FMPy goes on
            warnings = [m for status, m in log.messages if status == 1]  # fmi2Warning
            if needle is None:
                assert warnings == [], name
            else:
                assert len(warnings) == 1 and needle in warnings[0], (name, log.text())
        finally:
            s.freeInstance()
