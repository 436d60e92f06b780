"""Train a PPO policy (Stable-Baselines3) on SimModHeli/Hover-v0 and compare it with the
paper's LQ controller and with random actions.

    python examples/rl/train_hover.py --minutes 15 --out runs/hover
    python examples/rl/train_hover.py --evaluate runs/hover/ppo_hover.zip

Training steps ``--envs`` helicopters in one C++ call (simmodheli.envs.HelicopterSB3VecEnv),
normalises observations and rewards (VecNormalize), and stops after ``--minutes`` of wall
time or ``--timesteps`` environment steps. torch runs on ``--threads`` (1) thread.
Evaluation flies the deterministic policy on single Hover-v0 environments (gymnasium.make,
the registered 20 s episodes with gusts) with seeds 1000.. and prints the mean return and
episode length beside those of the LQ policy and of random actions on the same seeds.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import simmodheli.envs as envs
from simmodheli.envs import HelicopterSB3VecEnv


def evaluate(policy_fn, episodes: int, seed0: int = 1000, **options):
    """Mean return and length of policy_fn(env, obs) -> action over single Hover-v0 episodes."""
    env = gym.make("SimModHeli/Hover-v0", **options)
    returns, lengths = [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed0 + k)
        env.action_space.seed(seed0 + k)
        total, n, done = 0.0, 0, False
        while not done:
            obs, r, term, trunc, _ = env.step(policy_fn(env, obs))
            total += r
            n += 1
            done = term or trunc
        returns.append(total)
        lengths.append(n)
    env.close()
    return float(np.mean(returns)), float(np.std(returns)), float(np.mean(lengths))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=15.0, help="wall-time budget of the training")
    ap.add_argument("--timesteps", type=int, default=50_000_000, help="step budget of the training")
    ap.add_argument("--envs", type=int, default=32, help="helicopters stepped together")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    ap.add_argument("--out", type=Path, default=Path("runs/hover"))
    ap.add_argument("--evaluate", type=Path, default=None, help="only evaluate a saved model (.zip)")
    args = ap.parse_args(argv)

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    torch.set_num_threads(args.threads)

    if args.evaluate is None:
        args.out.mkdir(parents=True, exist_ok=True)
        raw = HelicopterSB3VecEnv(args.envs, "hover", gusts=4.0)
        raw.seed(args.seed)
        # VecMonitor records the true returns; VecNormalize scales what PPO sees.
        venv = VecNormalize(VecMonitor(raw), norm_obs=True, norm_reward=True, gamma=0.99)
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=2048, n_epochs=5, learning_rate=3e-4,
                    gamma=0.99, gae_lambda=0.95, clip_range=0.2, ent_coef=0.0,
                    policy_kwargs=dict(net_arch=[64, 64], log_std_init=-1.0), seed=args.seed, verbose=0)

        class Budget(BaseCallback):
            def __init__(self):
                super().__init__()
                self.t0 = time.perf_counter()
                self.log = []

            def _on_rollout_end(self):
                ep = [e["r"] for e in self.model.ep_info_buffer] if self.model.ep_info_buffer else []
                row = {"minutes": round((time.perf_counter() - self.t0) / 60, 2), "timesteps": self.num_timesteps,
                       "mean_return": round(float(np.mean(ep)), 1) if ep else None,
                       "mean_length": round(float(np.mean([e["l"] for e in self.model.ep_info_buffer])), 1)
                       if ep else None}
                self.log.append(row)
                if len(self.log) % 20 == 0:
                    print(json.dumps(row), flush=True)

            def _on_step(self):
                return (time.perf_counter() - self.t0) < args.minutes * 60

        cb = Budget()
        t0 = time.perf_counter()
        model.learn(total_timesteps=args.timesteps, callback=cb)
        wall = time.perf_counter() - t0
        model.save(args.out / "ppo_hover.zip")
        venv.save(str(args.out / "vecnormalize.pkl"))
        (args.out / "training_log.json").write_text(json.dumps(cb.log, indent=1))
        print(f"trained {model.num_timesteps} steps in {wall / 60:.1f} min "
              f"({model.num_timesteps / wall:.0f} steps/s including the PPO updates)")
        path = args.out / "ppo_hover.zip"
    else:
        path = args.evaluate
    model = PPO.load(path, device="cpu")
    norm = VecNormalize.load(str(path.parent / "vecnormalize.pkl"), HelicopterSB3VecEnv(1, "hover", gusts=4.0))
    norm.training = False

    def ppo(env, obs):
        a, _ = model.predict(norm.normalize_obs(obs[None, :]), deterministic=True)
        return np.clip(a[0], -1, 1).astype(np.float32)

    lq = {}

    def lq_policy(env, obs):
        if "p" not in lq:
            lq["p"] = envs.LQPolicy(env)
        return lq["p"].predict(obs, deterministic=True)[0]

    rows = [("PPO (deterministic)", evaluate(ppo, args.episodes)),
            ("LQ controller", evaluate(lq_policy, args.episodes)),
            ("random actions", evaluate(lambda env, obs: env.action_space.sample(), args.episodes))]
    print(f"\nHover-v0, {args.episodes} episodes (seeds 1000..), best possible return {envs.HOVER_STEPS}:")
    for name, (mean, std, length) in rows:
        print(f"  {name:20s} return {mean:7.1f} +- {std:5.1f}   length {length:6.1f} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
