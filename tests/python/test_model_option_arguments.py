"""Every model option of the table (C++ ``ModelOptions::fields()``, Python
``simmodheli.helicopter.OPTIONS``) reaches the model through every entry point that takes
model options: ``build_fmu`` / ``describe`` (the FMU's start value of the option), the
command line (``fmu``, ``fly``, ``montecarlo``) and the Gymnasium environments. The tests iterate the table, so an option
added to it and missing from one of them fails here."""
import zipfile

import numpy as np
import pytest

from simmodheli import _core, cli
from simmodheli.cli.common import model_options
from simmodheli.helicopter import NAMED_OPTION_VALUES, OPTIONS, Helicopter
from simmodheli.interop import fmu as smh_fmu

COMMANDS = ("fmu", "fly", "montecarlo")


def _other_value(row):
    """A value of the option other than its default: the other flag, or the first item that
    is not the default."""
    if row["type"] == "bool":
        return not row["default"]
    return [item for item, _ in row["items"] if item != row["default"]][0]


def _initial_state(name, value) -> dict:
    """Start values of an initial state the model with this option accepts (the FMUs here
    start at the <state>_0 parameters, not at a trim): a variable rotor speed at mr_omega."""
    heli = Helicopter(**{name: value})
    return {"omega_0": heli.params.mr_omega} if "omega" in heli.state_names else {}


def _fmu_start(row, value) -> float:
    """The FMU start value of an option's value: a flag 0 or 1, an item its number 1, 2, ..."""
    if row["type"] == "bool":
        return 1.0 if value else 0.0
    return float([item for item, _ in row["items"]].index(value) + 1)


def _start_values(text: str) -> dict:
    """name: value of a resources/start_values.txt."""
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0].isdigit():
            out[parts[2]] = float(parts[1])
    return out


def _cli_args(name, value):
    """The command-line arguments that set the option to ``value``."""
    flag = "--" + name.replace("_", "-")
    if name in NAMED_OPTION_VALUES:
        return [flag, NAMED_OPTION_VALUES[name][-1]]
    if OPTIONS[name]["type"] == "bool":
        return [flag] if value else ["--no-" + flag[2:]]
    return [flag, value]


def test_the_table_has_the_options_the_model_takes():
    assert list(OPTIONS) == list(Helicopter().options)
    assert {"flapping", "flybar", "rotor_speed", "ground", "servos", "gyroscopic", "inflow"} <= set(OPTIONS)


@pytest.mark.parametrize("name", list(OPTIONS))
def test_build_fmu_takes_every_option(name):
    row = OPTIONS[name]
    value = _other_value(row)
    start = _initial_state(name, value)
    _, text = smh_fmu.describe("xtreme", start_at_trim=False, starts=start, **{name: value})
    starts = _start_values(text)
    assert starts[name] == _fmu_start(row, value)
    for other, other_row in OPTIONS.items():  # the others at their defaults
        if other != name:
            assert starts[other] == _fmu_start(other_row, other_row["default"]), other
    # By position after the preset, in the table's order, as Helicopter takes them.
    position = list(OPTIONS).index(name)
    positional = [OPTIONS[k]["default"] for k in list(OPTIONS)[:position]] + [value]
    assert _start_values(smh_fmu.describe("xtreme", *positional, start_at_trim=False, starts=start)[1]) == starts


def test_build_fmu_refuses_an_unknown_option_by_name(tmp_path):
    with pytest.raises(ValueError, match="build_fmu: unknown option 'rotor_sped'"):
        smh_fmu.build_fmu(tmp_path / "x.fmu", rotor_sped="governed")
    with pytest.raises(ValueError, match="option 'flapping' given both by position and by name"):
        smh_fmu.describe("xtreme", "dynamic", flapping="quasi_steady")
    assert not (tmp_path / "x.fmu").exists()


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("name", list(OPTIONS))
def test_every_command_with_model_options_takes_every_option(command, name):
    parser = cli.build_parser()
    extra = {"fmu": ["--out", "x.fmu"], "montecarlo": ["--n", "1", "--out", "mc"], "fly": []}[command]
    defaults = model_options(parser.parse_args([command] + extra))
    assert set(defaults) == set(OPTIONS)
    for other, row in OPTIONS.items():  # the defaults are the table's (servos: none)
        assert defaults[other] == (None if other in NAMED_OPTION_VALUES else row["default"]), other
    value = _other_value(OPTIONS[name])
    args = parser.parse_args([command] + _cli_args(name, value) + extra)
    expected = NAMED_OPTION_VALUES[name][-1] if name in NAMED_OPTION_VALUES else value
    assert model_options(args) == {**defaults, name: expected}
    # The model they build takes them.
    assert Helicopter(**model_options(args)).options[name] == (True if name in NAMED_OPTION_VALUES else value)


@pytest.mark.parametrize("name", list(OPTIONS))
def test_simmodheli_fmu_writes_every_option(tmp_path, capsys, name):
    value = _other_value(OPTIONS[name])
    out = tmp_path / f"{name}.fmu"
    initial = [f"{k}={v}" for k, v in _initial_state(name, value).items()]
    argv = ["fmu", "--no-trim"] + _cli_args(name, value) + [a for s in initial for a in ("--set", s)]
    argv += ["--out", str(out)]
    assert cli.main(argv) == 0, capsys.readouterr().err
    shown = NAMED_OPTION_VALUES[name][-1] if name in NAMED_OPTION_VALUES else value
    assert f"{name} {shown}" in capsys.readouterr().out
    with zipfile.ZipFile(out) as z:
        starts = _start_values(z.read(f"resources/{_core.FMU_START_VALUES_FILE}").decode())
    expected = True if name in NAMED_OPTION_VALUES else value
    assert starts[name] == _fmu_start(OPTIONS[name], expected)


def _every_other_value(row):
    """Every value of the option other than its default."""
    if row["type"] == "bool":
        return [not row["default"]]
    return [item for item, _ in row["items"] if item != row["default"]]


@pytest.mark.parametrize("name,value", [(n, v) for n, r in OPTIONS.items() for v in _every_other_value(r)])
def test_the_environments_take_every_option(name, value):
    """The environments (make_config, HelicopterEnv, the vector env) build their model with
    every option of the table; the throttle model, whose fifth input is no action, is
    refused by name, and the free rotor, which has no trim to start from, as the trim's
    failure."""
    from simmodheli import TrimError
    from simmodheli.envs import HelicopterEnv, HelicopterVectorEnv
    from simmodheli.envs.config import make_config

    if (name, value) == ("rotor_speed", "throttle"):
        with pytest.raises(ValueError, match=r"rotor_speed = 'throttle': the model's inputs are \[.*'throttle'\]"):
            make_config("hover", rotor_speed="throttle")
        return
    if (name, value) == ("rotor_speed", "free"):
        with pytest.raises(TrimError):
            make_config("hover", rotor_speed="free")
        return
    kw = {name: value}
    if name == "ground":  # the skids' contact: the Simulator's presets, not fixed steps
        with pytest.raises(ValueError, match=r"integrator = 'etdrk4' with ground = True: .*integrator='cvode'"):
            make_config("hover", ground=True)
        kw["integrator"] = "cvode"
    cfg = make_config("hover", duration=0.1, **kw)
    assert cfg.heli.options == {**Helicopter().options, name: value}
    env = HelicopterEnv("hover", duration=0.1, **kw)
    obs, _ = env.reset(seed=3)
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample() * 0.1)
        assert not terminated and np.all(np.isfinite(obs)) and reward > 0, info
    venv = HelicopterVectorEnv(2, "hover", duration=0.1, **kw)
    obs, _ = venv.reset(seed=3)
    obs, reward, terminated, truncated, _ = venv.step(np.zeros((2, 4), dtype=np.float32))
    assert not terminated.any() and np.all(np.isfinite(obs))


def test_the_environments_refuse_an_unknown_option_by_name():
    from simmodheli.envs.config import make_config

    with pytest.raises(ValueError, match="environment: unknown option 'rotor_sped'"):
        make_config("hover", rotor_sped="governed")
