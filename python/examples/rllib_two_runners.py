"""Ray RLlib PPO on TopoNav's high level (the meta-controller) with two
env runners: the engine for spreading training across cores and machines.

Each env runner is a process of its own holding a TopoNav environment
(the Rust simulator and the trained sub-controller); the learner updates
the policy from their batches. The observation is the meta-controller's
state; a slot without a candidate is replaced by the goal (slot 0), so
plain PPO works without action masking.

    pip install ./python "ray[rllib]" torch
    python python/examples/rllib_two_runners.py --iterations 3
"""

import argparse
import time

import ray
from ray.rllib.algorithms.ppo import PPOConfig
from ray.tune.registry import register_env


def make_env(cfg):
    import toponav  # in each env runner process

    return toponav.HighLevelEnv(scenario=cfg.get("scenario", "open"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--iterations", type=int, default=3)
    ap.add_argument("--runners", type=int, default=2)
    args = ap.parse_args()

    # A local Ray instance on the loopback interface only (for a cluster,
    # see Ray's docs: `ray start --head` and `ray.init(address=...)`).
    ray.init(
        num_cpus=max(2, args.runners + 1),
        include_dashboard=False,
        log_to_driver=False,
        _node_ip_address="127.0.0.1",
    )
    register_env("toponav-high", make_env)
    config = (
        PPOConfig()
        .environment("toponav-high", env_config={"scenario": "open"})
        .env_runners(num_env_runners=args.runners, rollout_fragment_length=64)
        .training(train_batch_size_per_learner=256, minibatch_size=64, num_epochs=4, lr=3e-4)
        .debugging(seed=0)
    )
    algo = config.build_algo()
    for i in range(args.iterations):
        t = time.time()
        res = algo.train()
        runners = res.get("env_runners", {})
        print(
            f"iteration {i + 1}: {time.time() - t:.1f} s, "
            f"env steps {runners.get('num_env_steps_sampled_lifetime', '?')}, "
            f"episodes {runners.get('num_episodes_lifetime', '?')}, "
            f"mean return {runners.get('episode_return_mean', float('nan')):.3f}"
        )
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
