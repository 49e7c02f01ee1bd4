"""A Gymnasium vector env over the Rust simulator: ``num_envs`` TopoNav
environments, each on its own Rust thread, stepped in parallel (the GIL is
released while they run). Autoreset: next step (Gymnasium's default): the
step after an episode ends resets that env and ignores its action.

A step is one native call: the threads write their replies into numpy
arrays allocated once (``toponav._native.NativeVecEnv.arrays()``), and the
observation is clipped from them into buffers allocated once. With
``copy=False`` the step returns those buffers themselves (the next step
overwrites them); with ``copy=True`` (the default, as in Gymnasium's own
vector envs) it returns copies.

Seeding: ``reset(seed=s)`` seeds env i's episode stream with s + i (a list
gives one seed per env), as Gymnasium's own vector envs do.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _common as c

__all__ = ["TopoNavVectorEnv"]

# The info fields of a step (the single env's names), as native columns.
INFO_KEYS = (
    "action_mask",
    "extrinsic_reward",
    "subgoal_reached",
    "subgoal",
    "option_decisions",
    "candidates",
    "pose",
    "time_s",
    "success",
    "collisions",
    "path_length_m",
    "shortest_path_m",
    "final_goal_distance_m",
    "sim_steps",
)


class TopoNavVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`toponav.envs.TopoNavEnv` (same
    arguments, ``detector`` included), stepped in parallel on Rust threads.
    ``copy``: return copies of the observation and info arrays (default),
    or the env's own buffers, rewritten by the next step."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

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
        copy: bool = True,
    ):
        self._c = c.NativeCopies(
            num_envs, level, scenario, map_yaml, start, goal, method, split, reward, config, size, detector
        )
        self.level, self.num_envs = self._c.level, self._c.n
        self.split, self.reward_kind = split, reward
        self.copy = bool(copy)
        self._d = self._c.d
        self.single_observation_space = self._c.observation_space
        self.single_action_space = self._c.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._a = self._c.a
        self._all = np.arange(self.num_envs, dtype=np.int64)
        self._reward = np.zeros(self.num_envs)
        self._term = np.zeros(self.num_envs, dtype=bool)
        self._trunc = np.zeros(self.num_envs, dtype=bool)
        self._present = np.ones(self.num_envs, dtype=bool)

    def describe(self) -> dict:
        """Sizes and settings, as :meth:`toponav.envs.TopoNavEnv.describe`."""
        return dict(self._d)

    def _info(self) -> dict:
        a, cp = self._a, self.copy
        info = {}
        for k in INFO_KEYS:
            info[k] = a[k].copy() if cp else a[k]
            info["_" + k] = self._present
        info["category"] = c.CATEGORY_NAMES[a["category"]]
        info["_category"] = self._present
        return info

    def _observation(self):
        obs = self._c.obs.fill(self._a["state"], self.num_envs)
        return self._c.obs.copy() if self.copy else obs

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError("TopoNavVectorEnv.reset takes no options")
        if seed is not None:
            self._c.seed(seed)
        self._c.step(self._c.resets(range(self.num_envs)))
        self._autoreset[:] = False
        self._started = True
        return self._observation(), self._info()

    def step(self, actions):
        if not self._started:
            raise RuntimeError("step() before reset()")
        actions = np.asarray(actions).reshape(self.num_envs)
        if self._autoreset.any():
            resets = self._c.resets(np.flatnonzero(self._autoreset))
            ids = np.flatnonzero(~self._autoreset).astype(np.int64)
        else:
            resets, ids = [], self._all
        self._c.step(resets, ids, np.ascontiguousarray(actions[ids], dtype=np.int64))
        a = self._a
        np.copyto(self._reward, self._c.reward_column())
        np.copyto(self._term, a["terminated"])
        np.copyto(self._trunc, a["truncated"])
        for i, *_ in resets:
            self._reward[i], self._term[i], self._trunc[i] = 0.0, False, False
        self._autoreset = self._term | self._trunc
        if self.copy:
            return self._observation(), self._reward.copy(), self._term.copy(), self._trunc.copy(), self._info()
        return self._observation(), self._reward, self._term, self._trunc, self._info()

    def close_extras(self, **kwargs):
        self._c = None
