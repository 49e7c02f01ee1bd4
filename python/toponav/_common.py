"""What the low- and high-level environments and the vector env share:
observation spaces, turning the native replies into observations, and
drawing episodes (world seed, start/goal pair, noise seed) from a seed
range."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium import spaces

# The three disjoint seed ranges of world seeds (toponav-core's seeds.rs):
# training and validation for learning and tuning, evaluation for reported
# numbers only.
SPLITS = {
    "training": 0,
    "validation": 1_000_000,
    "evaluation": 2_000_000,
}
SPLIT_SIZE = 1_000_000

LEVELS = {"low": "low", "sub": "low", "high": "high", "meta": "high"}

CATEGORIES = ("goal", "landmark", "frontier", "generated")

# Bound of the high-level observation's values (see observation_space).
META_BOUND = 10.0


def level_name(level: str) -> str:
    try:
        return LEVELS[level]
    except KeyError:
        raise ValueError(
            f"level {level!r}: expected 'low' (motion primitives) or 'high' (subgoal slots)"
        ) from None


def split_start(split: str) -> int:
    try:
        return SPLITS[split]
    except KeyError:
        raise ValueError(f"split {split!r}: expected one of {', '.join(SPLITS)}") from None


def checked_args(level, scenario, map_yaml, start, goal, method, split, reward, config, size):
    """Checks the constructor arguments every environment class takes;
    returns the level name and the native constructor's keyword arguments
    (a map file replaces the default scenario)."""
    level = level_name(level)
    split_start(split)
    if reward not in ("intrinsic", "extrinsic"):
        raise ValueError(f"reward {reward!r}: expected 'intrinsic' or 'extrinsic'")
    if map_yaml is not None and scenario == "open":
        scenario = None
    return level, native_kwargs(scenario, map_yaml, start, goal, method, config, size)


def native_kwargs(scenario, map_yaml, start, goal, method, config, size) -> dict[str, Any]:
    """Keyword arguments of the native constructors (paths as strings)."""
    return dict(
        scenario=scenario,
        map_yaml=None if map_yaml is None else os.fspath(map_yaml),
        start=None if start is None else tuple(float(x) for x in start),
        goal=None if goal is None else tuple(float(x) for x in goal),
        method=method,
        config=None if config is None else os.fspath(config),
        size=None if size is None else float(size),
    )


def observation_space(level: str, d: dict) -> spaces.Space:
    """The observation space of a level, from the native `describe()`.

    Low level: the sub-controller's state, split in three (all float32):
    ``scan`` (minimum obstacle range per sector, clipped and divided by the
    clip: 1 = free; sector i spans robot-frame angles
    [-pi + i 2pi/n, -pi + (i+1) 2pi/n)), ``subgoal`` (d/(d+5 m), min(d, 2 m)/2 m,
    cos and sin of the bearing, robot frame) and ``velocity`` (v/v_max,
    w/w_max, clamped to [-2, 2]).

    High level: the meta-controller's state as one float32 vector (the
    global block, then one block per candidate slot; see
    crates/toponav-learn/src/hdqn/features.rs). Its values are squashed
    distances, cosines, flags, ratios and a unit-scale projection of each
    node's feature, inside [-10, 10] (clipped there, should one not be).
    """
    if level == "low":
        n_scan, n_sub, n_vel = d["parts"]
        return spaces.Dict(
            {
                "scan": spaces.Box(0.0, 1.0, (n_scan,), np.float32),
                "subgoal": spaces.Box(-1.0, 1.0, (n_sub,), np.float32),
                "velocity": spaces.Box(-2.0, 2.0, (n_vel,), np.float32),
            }
        )
    return spaces.Box(-META_BOUND, META_BOUND, (d["state_dim"],), np.float32)


def observation(level: str, d: dict, state: np.ndarray):
    """The observation of a level from the native state vector."""
    if level == "low":
        n_scan, n_sub, _ = d["parts"]
        return {
            "scan": np.clip(state[:n_scan], 0.0, 1.0),
            "subgoal": np.clip(state[n_scan : n_scan + n_sub], -1.0, 1.0),
            "velocity": np.clip(state[n_scan + n_sub :], -2.0, 2.0),
        }
    return np.clip(state, -META_BOUND, META_BOUND)


def make_info(mask: np.ndarray, extrinsic: float, raw: dict, max_candidates: int) -> dict:
    """The step's info: the action mask first, then what the native side
    said. ``candidates`` is always (max_candidates, 3): robot-frame x, y in
    metres and the category index (0 goal, 1 landmark, 2 frontier,
    3 generated) per slot; an empty slot (and every slot at the low level)
    reads (0, 0, -1)."""
    info = {"action_mask": mask.astype(bool), "extrinsic_reward": float(extrinsic)}
    info.update(raw)
    cand = np.zeros((max_candidates, 3))
    cand[:, 2] = -1.0
    got = np.asarray(info.get("candidates", []), dtype=np.float64).reshape(-1, 3)
    cand[: len(got)] = got[:max_candidates]
    info["candidates"] = cand
    for k in ("subgoal", "pose"):
        info[k] = np.asarray(info[k], dtype=np.float64)
    return info


def draw_episode(rng: np.random.Generator, split: str, pairs_per_world: int):
    """A world seed from the split (for a map file: where the landmarks and
    the sampled pairs go), a start/goal pair and a noise seed."""
    world_seed = split_start(split) + int(rng.integers(0, SPLIT_SIZE))
    pair = int(rng.integers(0, pairs_per_world))
    seed = int(rng.integers(0, 2**62))
    return world_seed, pair, seed


# The ``category`` info of each reply by the native column's index
# (-1, the last entry, for none: high-level steps and episode ends).
CATEGORY_NAMES = np.array(list(CATEGORIES) + [""], dtype=object)


class ObservationBuffers:
    """Observation arrays of ``rows`` rows, allocated once and refilled
    from the native state rows (the vector env's and the pool's)."""

    def __init__(self, level: str, d: dict, rows: int):
        self.level = level
        if level == "low":
            n_scan, n_sub, n_vel = d["parts"]
            self._cuts = (n_scan, n_scan + n_sub)
            self.arrays = {
                "scan": np.zeros((rows, n_scan), np.float32),
                "subgoal": np.zeros((rows, n_sub), np.float32),
                "velocity": np.zeros((rows, n_vel), np.float32),
            }
        else:
            self.arrays = np.zeros((rows, d["state_dim"]), np.float32)
        self._rows = rows
        self._last = self.arrays

    def fill(self, state: np.ndarray, k: int):
        """Clips the first ``k`` state rows into the buffers; returns the
        observation (views of the buffers, ``k`` rows)."""
        if self.level == "low":
            a, b = self._cuts
            o = self.arrays
            np.clip(state[:k, :a], 0.0, 1.0, out=o["scan"][:k])
            np.clip(state[:k, a:b], -1.0, 1.0, out=o["subgoal"][:k])
            np.clip(state[:k, b:], -2.0, 2.0, out=o["velocity"][:k])
            self._last = o if k == self._rows else {n: v[:k] for n, v in o.items()}
        else:
            np.clip(state[:k], -META_BOUND, META_BOUND, out=self.arrays[:k])
            self._last = self.arrays if k == self._rows else self.arrays[:k]
        return self._last

    def copy(self):
        """A copy of the last observation."""
        if self.level == "low":
            return {n: v.copy() for n, v in self._last.items()}
        return self._last.copy()


_NO_IDS = np.zeros(0, dtype=np.int64)


class NativeCopies:
    """What the vector env, the pool and the SB3 VecEnv share: ``n``
    environments of the native vector class with their reply arrays,
    observation buffers and per-copy episode streams (seeded like
    Gymnasium's vector envs: copy i with seed + i)."""

    def __init__(self, n, level, scenario, map_yaml, start, goal, method, split, reward, config, size, detector):
        from ._native import NativeVecEnv

        self.level, kw = checked_args(level, scenario, map_yaml, start, goal, method, split, reward, config, size)
        self.n = int(n)
        self.split = split
        self.reward_kind = reward
        self.native = NativeVecEnv(self.n, self.level, detector=detector, **kw)
        self.d = self.native.describe()
        self.pairs = 1 if start is not None else self.d["pairs_per_world"]
        self.observation_space = observation_space(self.level, self.d)
        self.action_space = spaces.Discrete(self.d["n_actions"])
        self.rngs = [np.random.default_rng() for _ in range(self.n)]
        self.a = self.native.arrays()
        self.obs = ObservationBuffers(self.level, self.d, self.n)

    def seed(self, seed) -> None:
        """Copy i's episode stream from ``seed + i`` (a list: one seed each)."""
        seeds = list(seed) if isinstance(seed, (list, tuple)) else [seed + i for i in range(self.n)]
        if len(seeds) != self.n:
            raise ValueError(f"{len(seeds)} seeds for {self.n} envs")
        self.rngs = [np.random.default_rng(s) for s in seeds]

    def resets(self, ids) -> list:
        """Reset commands ``(id, world_seed, pair, seed)`` drawn from each
        copy's stream."""
        return [(int(i), *draw_episode(self.rngs[i], self.split, self.pairs)) for i in ids]

    def reward_column(self) -> np.ndarray:
        """The reward the env was asked for, by row."""
        return self.a["reward"] if self.reward_kind == "intrinsic" else self.a["extrinsic_reward"]

    def step(self, resets, ids=_NO_IDS, acts=_NO_IDS) -> bool:
        """One synchronous native step (rows by id); a reset whose episode
        ends before its first decision (a start inside the goal radius) is
        drawn again, up to 20 times. False if some still ended at once."""
        self.native.step(resets, ids, acts)
        for _ in range(20):
            if not resets:
                return True
            ended = self.a["terminated"] | self.a["truncated"]
            resets = self.resets([i for i, *_ in resets if ended[i]])
            if resets:
                self.native.step(resets, _NO_IDS, _NO_IDS)
        return not resets
