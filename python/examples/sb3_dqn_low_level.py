"""Stable-Baselines3 DQN as TopoNav's sub-controller (the low level).

The trained meta-controller of `toponav` picks the subgoals; SB3's DQN
learns to drive to them from the same state the Rust sub-controller sees
(scan sectors, subgoal, velocity) and the same intrinsic reward. After
training it is evaluated through TopoNav's harness beside `toponav` on
evaluation seeds, and the rows are printed.

    pip install ./python stable-baselines3     # pulls in PyTorch
    python python/examples/sb3_dqn_low_level.py --steps 5000

Training uses training seeds (the env's default split); the evaluation
uses evaluation seeds (2,000,000 on), as `toponav eval` does.
"""

import argparse
import time

import gymnasium as gym
import numpy as np
from stable_baselines3 import DQN

import toponav


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=5000, help="environment steps (decisions) to train")
    ap.add_argument("--episodes", type=int, default=10, help="evaluation episodes per method")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="runs/sb3-dqn-low-level")
    args = ap.parse_args()

    env = gym.make("TopoNav/Open-v0")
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
    print(f"trained {args.steps} steps in {wall:.1f} s ({args.steps / wall:.0f} steps/s, learning included)")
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
