"""Stable-Baselines3 DQN as TopoNav's sub-controller (the low level).

The trained meta-controller of `toponav` picks the subgoals; SB3's DQN
learns to drive to them from the same state the Rust sub-controller sees
(scan sectors, subgoal, velocity) and the same intrinsic reward. After
training it is evaluated through TopoNav's harness beside `toponav` on
evaluation seeds, and the rows are printed.

    pip install ./python stable-baselines3     # pulls in PyTorch
    python python/examples/sb3_dqn_low_level.py --steps 5000
    python python/examples/sb3_dqn_low_level.py --steps 5000 --num-envs 2

``--num-envs N`` trains on ``toponav.sb3.TopoNavSB3VecEnv`` (N copies on
Rust threads, stepped in parallel); without it, on ``gym.make`` wrapped in
SB3's DummyVecEnv, as SB3 does by default. The script prints the training
steps/s and the share of the time spent in the environments (the rest is
the learner's: action selection, replay, gradient steps).

Training uses training seeds (the env's default split); the evaluation
uses evaluation seeds (2,000,000 on), as `toponav eval` does.
"""

import argparse
import time

import gymnasium as gym
import numpy as np
from stable_baselines3 import DQN

import toponav


class TimedEnv(gym.Wrapper):
    """Counts the seconds spent in the env's reset and step."""

    def __init__(self, env):
        super().__init__(env)
        self.env_time_s = 0.0

    def reset(self, **kw):
        t = time.perf_counter()
        out = self.env.reset(**kw)
        self.env_time_s += time.perf_counter() - t
        return out

    def step(self, action):
        t = time.perf_counter()
        out = self.env.step(action)
        self.env_time_s += time.perf_counter() - t
        return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=5000, help="environment steps (decisions) to train")
    ap.add_argument("--episodes", type=int, default=10, help="evaluation episodes per method")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="runs/sb3-dqn-low-level")
    ap.add_argument("--num-envs", type=int, default=0, help="copies on Rust threads (toponav.sb3); 0: gym.make + DummyVecEnv")
    ap.add_argument("--no-eval", action="store_true", help="train only (for timing)")
    args = ap.parse_args()

    if args.num_envs > 0:
        from toponav.sb3 import TopoNavSB3VecEnv

        env = TopoNavSB3VecEnv(num_envs=args.num_envs, scenario="open")
        env.seed(args.seed)
        env_time = lambda: env.env_time_s  # noqa: E731
    else:
        env = TimedEnv(gym.make("TopoNav/Open-v0"))
        env_time = lambda: env.env_time_s  # noqa: E731
    model = DQN(
        "MultiInputPolicy",
        env,
        learning_rate=5e-4,
        buffer_size=50_000,
        learning_starts=500,
        batch_size=64,
        train_freq=1,
        target_update_interval=500,
        exploration_fraction=0.5,
        exploration_final_eps=0.05,
        seed=args.seed,
        verbose=0,
        device="cpu",
    )
    t = time.time()
    model.learn(total_timesteps=args.steps, log_interval=10, progress_bar=False)
    wall = time.time() - t
    share = env_time() / wall
    print(
        f"trained {args.steps} steps in {wall:.1f} s ({args.steps / wall:.0f} steps/s, learning included): "
        f"{100 * share:.0f} % of the time in the environments, {100 * (1 - share):.0f} % in the learner"
    )
    if args.no_eval:
        return
    eps = [ep for ep in model.ep_info_buffer]
    if eps:
        r = [e["r"] for e in eps]
        print(f"last {len(r)} training episodes: mean return {np.mean(r):.2f}")

    def policy(obs, info):
        batch = {k: v[None] for k, v in obs.items()}
        action, _ = model.predict(batch, deterministic=True)
        return int(action[0])

    rows = toponav.evaluate(
        policy,
        name="sb3-dqn",
        level="low",
        methods=["toponav"],
        scenarios=["open"],
        episodes=args.episodes,
        out=args.out,
    )
    print("| method | success % | SPL | collisions/ep |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['method']} | {100 * r['success_rate']:.0f} | {r['spl']:.3f} | {r['collisions_per_episode']:.2f} |")
    print(f"wrote {args.out}/REPORT.md")


if __name__ == "__main__":
    main()
