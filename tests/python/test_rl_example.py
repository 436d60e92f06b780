"""Smoke test of examples/rl (opt-in: SIMMODHELI_RL_SMOKE=1, with stable-baselines3 and
torch installed, e.g. pip install 'simmodheli[rl]' after the CPU build of torch): a few
seconds of PPO training through the package's SB3 VecEnv over the vector environment, a save, a
load and an evaluation."""
import os
import sys
from pathlib import Path

import pytest

if os.environ.get("SIMMODHELI_RL_SMOKE") != "1":
    pytest.skip("the RL example's smoke test is opt-in: set SIMMODHELI_RL_SMOKE=1", allow_module_level=True)
pytest.importorskip("stable_baselines3")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rl"
sys.path.insert(0, str(EXAMPLE))  # train_hover


def test_sb3_vec_env_and_training(tmp_path, capsys):
    import numpy as np
    from stable_baselines3.common.env_checker import check_env  # noqa: F401  (import works)
    from simmodheli.envs import HelicopterSB3VecEnv

    venv = HelicopterSB3VecEnv(3, "hover", duration=0.2)
    venv.seed(4)
    obs = venv.reset()
    assert obs.shape == (3, 20)
    dones_seen = 0
    for _ in range(12):
        venv.step_async(np.zeros((3, 4), dtype=np.float32))
        obs, rew, dones, infos = venv.step_wait()
        for i in np.flatnonzero(dones):
            assert infos[i]["terminal_observation"].shape == (20,)
            assert infos[i]["TimeLimit.truncated"]
            dones_seen += 1
    assert dones_seen == 3  # 10-step episodes, reset within the step
    import train_hover

    assert train_hover.main(["--minutes", "0.1", "--envs", "4", "--episodes", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "PPO (deterministic)" in out and "LQ controller" in out
    assert (tmp_path / "ppo_hover.zip").exists()
