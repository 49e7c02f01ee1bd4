"""A Stable-Baselines3 ``VecEnv`` over TopoNav's Rust threads (needs
``stable-baselines3``; not imported by ``import toponav``).

    from toponav.sb3 import TopoNavSB3VecEnv
    venv = TopoNavSB3VecEnv(num_envs=2, scenario="open")
    model = stable_baselines3.DQN("MultiInputPolicy", venv)

``num_envs`` environments step in parallel, one Rust thread each, with the
GIL released; ``step_async`` hands the actions over and returns at once,
so the learner's work between ``step_async`` and ``step_wait`` overlaps
with the environments'. SB3's conventions: an env whose episode ended is
reset in the same step, its last observation in
``infos[i]["terminal_observation"]``, ``infos[i]["TimeLimit.truncated"]``
set when the time limit (not the goal) ended it, ``infos[i]["is_success"]``
at the end of every episode. ``env_method("action_masks")`` gives the
masks (sb3-contrib's MaskablePPO).

Seeding: ``seed(s)`` before ``reset()`` seeds env i's episode stream with
s + i, as for :class:`toponav.TopoNavVectorEnv`; the same seeds and actions
give the same episodes as the single env.
"""

from __future__ import annotations

import time
from typing import Optional

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from . import _common as c

__all__ = ["TopoNavSB3VecEnv"]


class TopoNavSB3VecEnv(VecEnv):
    """``num_envs`` TopoNav environments as an SB3 ``VecEnv``; the other
    arguments as :class:`toponav.envs.TopoNavEnv`'s."""

    def __init__(
        self,
        num_envs: int = 2,
        level: str = "low",
        scenario: Optional[str] = "open",
        map_yaml=None,
        start=None,
        goal=None,
        method: str = "toponav",
        split: str = "training",
        reward: str = "intrinsic",
        config=None,
        size: Optional[float] = None,
        detector: Optional[str] = None,
    ):
        self._c = c.NativeCopies(
            num_envs, level, scenario, map_yaml, start, goal, method, split, reward, config, size, detector
        )
        self.level, self.split, self.reward_kind = self._c.level, split, reward
        self._native, self._a, self._obs = self._c.native, self._c.a, self._c.obs
        self.render_mode = None
        super().__init__(self._c.n, self._c.observation_space, self._c.action_space)
        self._all = np.arange(self.num_envs, dtype=np.int64)
        #: Seconds spent waiting for the environments (the rest of a
        #: training run is the learner's).
        self.env_time_s = 0.0

    def _redraw(self, ids) -> None:
        """Resets ``ids`` (rows by id), redrawing episodes that end before
        their first decision."""
        if not self._c.step(self._c.resets(ids)):
            raise RuntimeError("episodes keep ending before their first decision; check the start/goal pairs")

    def reset(self):
        t = time.perf_counter()
        for i, s in enumerate(self._seeds):
            if s is not None:
                self._c.rngs[i] = np.random.default_rng(s)
        self._reset_seeds()
        self._redraw(list(range(self.num_envs)))
        self.env_time_s += time.perf_counter() - t
        return _copy(self._obs.fill(self._a["state"], self.num_envs))

    def step_async(self, actions) -> None:
        t = time.perf_counter()
        acts = np.ascontiguousarray(np.asarray(actions).reshape(self.num_envs), dtype=np.int64)
        self._native.send_actions(self._all, acts)
        self.env_time_s += time.perf_counter() - t

    def step_wait(self):
        t = time.perf_counter()
        a = self._a
        self._native.recv(self.num_envs, 0, True)
        obs = self._obs.fill(a["state"], self.num_envs)
        rewards = self._c.reward_column().astype(np.float32)
        term, trunc = a["terminated"].copy(), a["truncated"].copy()
        dones = term | trunc
        infos = [{} for _ in range(self.num_envs)]
        done_ids = np.flatnonzero(dones)
        for i in done_ids:
            infos[i]["terminal_observation"] = _row(obs, i)
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            infos[i]["is_success"] = bool(a["success"][i])
        if len(done_ids):
            self._redraw(list(done_ids))
            obs = self._obs.fill(a["state"], self.num_envs)
        self.env_time_s += time.perf_counter() - t
        return _copy(obs), rewards, dones, infos

    def action_masks(self) -> np.ndarray:
        """The allowed actions of every env now (num_envs x n_actions)."""
        return self._a["action_mask"].copy()

    def close(self) -> None:
        self._c = self._native = None

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError(f"TopoNavSB3VecEnv has no per-env attribute {attr_name!r} to set")

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        idx = list(self._indices(indices))
        if method_name == "action_masks":
            m = self.action_masks()
            return [m[i] for i in idx]
        raise AttributeError(f"TopoNavSB3VecEnv: env method {method_name!r} is not available")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices


def _row(obs, i):
    if isinstance(obs, dict):
        return {k: v[i].copy() for k, v in obs.items()}
    return obs[i].copy()


def _copy(obs):
    if isinstance(obs, dict):
        return {k: v.copy() for k, v in obs.items()}
    return obs.copy()
