"""Steps per second of TopoNav's Python environments, as an RL user
measures them: random actions on ``TopoNav/Open-v0`` (the low level:
every step is one sub-controller decision, 0.3 s of simulated time),
side by side in one run:

- one env (``gym.make``), CNN detector and ``detector="oracle"``, with
  where a step's time goes: Gymnasium's wrappers, our Python class, the
  handoff to the episode thread and the conversion of the reply, and the
  Rust work (simulator, agent, detector) the thread reports;
- the native vector env (``toponav.TopoNavVectorEnv``) at num_envs 1..8;
- Gymnasium's own ``AsyncVectorEnv`` (one subprocess per copy) over the
  same env at the same num_envs: the baseline;
- the asynchronous pool (``toponav.TopoNavEnvPool``, send/recv) with 4
  copies and batches of 2.

CPU is the process's CPU time over wall time (all threads; for
AsyncVectorEnv its subprocesses' too): 200 % is both cores busy.

    python bench/py_envs.py [--seconds 5] [--envs 1,2,4,8] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium as gym
import numpy as np

import toponav

TICK = os.sysconf("SC_CLK_TCK")


def child_cpu(pids) -> float:
    total = 0.0
    for p in pids:
        try:
            with open(f"/proc/{p}/stat") as f:
                parts = f.read().rsplit(")", 1)[1].split()
            total += (int(parts[11]) + int(parts[12])) / TICK
        except (OSError, IndexError, ValueError):
            pass
    return total


class Clock:
    """Wall and CPU time of a measured stretch (children by pid)."""

    def __init__(self, pids=()):
        self.pids = list(pids)
        self.w0, self.c0, self.k0 = time.perf_counter(), time.process_time(), child_cpu(self.pids)

    def stop(self):
        wall = time.perf_counter() - self.w0
        cpu = time.process_time() - self.c0 + child_cpu(self.pids) - self.k0
        return wall, 100.0 * cpu / wall


def single(seconds: float, detector, layer: str) -> dict:
    """One env; ``layer``: 'gym' (gym.make, wrappers included), 'class'
    (the TopoNavEnv itself) or 'native' (the extension's step)."""
    env = gym.make("TopoNav/Open-v0", detector=detector)
    raw = env.unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    n_act = raw.action_space.n
    step = {"gym": env.step, "class": raw.step}.get(layer)
    steps, work0 = 0, raw._native.work_seconds()
    for _ in range(50):  # warm-up
        _, _, te, tr, _ = env.step(int(rng.integers(n_act)))
        if te or tr:
            env.reset()
    work0 = raw._native.work_seconds()
    clock = Clock()
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        for _ in range(20):
            a = int(rng.integers(n_act))
            if layer == "native":
                out = raw._native.step(a)
                done = out[4] or out[5]
            else:
                _, _, te, tr, _ = step(a)
                done = te or tr
            steps += 1
            if done:
                env.reset()
    wall, cpu = clock.stop()
    work = raw._native.work_seconds() - work0
    env.close()
    return {"steps": steps, "wall_s": wall, "steps_per_s": steps / wall, "cpu_pct": cpu, "rust_work_ms_per_step": 1e3 * work / steps}


def vector(seconds: float, n: int, detector, kind: str) -> dict:
    if kind == "native":
        venv = toponav.TopoNavVectorEnv(num_envs=n, detector=detector)
        pids = []
    else:
        venv = gym.vector.AsyncVectorEnv([lambda: gym.make("TopoNav/Open-v0", detector=detector) for _ in range(n)])
        pids = [p.pid for p in venv.processes]
    venv.reset(seed=0)
    venv.action_space.seed(0)
    for _ in range(20):
        venv.step(venv.action_space.sample())
    steps = 0
    clock = Clock(pids)
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        for _ in range(10):
            venv.step(venv.action_space.sample())
            steps += n
    wall, cpu = clock.stop()
    venv.close()
    return {"num_envs": n, "steps": steps, "wall_s": wall, "steps_per_s": steps / wall, "cpu_pct": cpu}


def pool(seconds: float, n: int, batch: int, detector) -> dict:
    p = toponav.TopoNavEnvPool(num_envs=n, batch_size=batch, detector=detector, copy=False)
    rng = np.random.default_rng(0)
    p.async_reset(seed=0)
    n_act = p.single_action_space.n
    for _ in range(20):
        _, _, _, _, info = p.recv()
        p.send(rng.integers(n_act, size=batch), info["env_id"])
    steps = 0
    clock = Clock()
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        for _ in range(10):
            _, _, _, _, info = p.recv()
            p.send(rng.integers(n_act, size=batch), info["env_id"])
            steps += batch
    wall, cpu = clock.stop()
    return {"num_envs": n, "batch_size": batch, "steps": steps, "wall_s": wall, "steps_per_s": steps / wall, "cpu_pct": cpu}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=5.0, help="measured seconds per configuration")
    ap.add_argument("--envs", default="1,2,4,8", help="num_envs values of the vector envs")
    ap.add_argument("--no-baseline", action="store_true", help="skip Gymnasium's AsyncVectorEnv")
    ap.add_argument("--out", default="bench/results/py_envs.json")
    args = ap.parse_args()
    envs = [int(x) for x in args.envs.split(",")]
    res = {"cpus": os.cpu_count(), "seconds": args.seconds, "single": {}, "vector": [], "pool": []}
    for det in (None, "oracle"):
        name = det or "cnn"
        for layer in ("gym", "class", "native"):
            r = single(args.seconds, det, layer)
            res["single"][f"{name}/{layer}"] = r
            print(f"single {name:6} {layer:6}: {r['steps_per_s']:7.0f} steps/s  cpu {r['cpu_pct']:4.0f} %  rust work {r['rust_work_ms_per_step']:.3f} ms/step", flush=True)
    for det in (None, "oracle"):
        kinds = ["native"] if args.no_baseline else ["native", "gymnasium-async"]
        for kind in kinds:
            for n in envs:
                r = vector(args.seconds, n, det, kind)
                r.update(kind=kind, detector=det or "cnn")
                res["vector"].append(r)
                print(f"vector {det or 'cnn':6} {kind:16} n={n}: {r['steps_per_s']:7.0f} steps/s  cpu {r['cpu_pct']:4.0f} %", flush=True)
    for det in (None, "oracle"):
        r = pool(args.seconds, 4, 2, det)
        r["detector"] = det or "cnn"
        res["pool"].append(r)
        print(f"pool   {det or 'cnn':6} n=4 batch=2: {r['steps_per_s']:7.0f} steps/s  cpu {r['cpu_pct']:4.0f} %", flush=True)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
