"""A Gymnasium vector env over the Rust simulator: ``num_envs`` TopoNav
environments, each on its own Rust thread, stepped in parallel (the GIL is
released while they run). Autoreset: next step (Gymnasium's default): the
step after an episode ends resets that env and ignores its action.

Seeding: ``reset(seed=s)`` seeds env i's episode stream with s + i (a list
gives one seed per env), as Gymnasium's own vector envs do.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from . import _common as c
from ._native import NativeVecEnv

__all__ = ["TopoNavVectorEnv"]


class TopoNavVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`toponav.envs.TopoNavEnv` (same
    arguments), stepped in parallel on Rust threads."""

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
    ):
        self.level, kw = c.checked_args(
            level, scenario, map_yaml, start, goal, method, split, reward, config, size
        )
        self.num_envs = int(num_envs)
        self.split = split
        self.reward_kind = reward
        self._native = NativeVecEnv(self.num_envs, self.level, **kw)
        self._d = self._native.describe()
        self._pairs = 1 if start is not None else self._d["pairs_per_world"]
        self.single_observation_space = c.observation_space(self.level, self._d)
        self.single_action_space = spaces.Discrete(self._d["n_actions"])
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs = [np.random.default_rng() for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False

    def describe(self) -> dict:
        """Sizes and settings, as :meth:`toponav.envs.TopoNavEnv.describe`."""
        return dict(self._d)

    def _draw(self, i: int):
        return c.draw_episode(self._rngs[i], self.split, self._pairs)

    def _collect(self, replies, rewards, terms, truncs, infos, obs_list):
        for i, (state, mask, reward, extrinsic, terminated, truncated, raw) in replies:
            obs_list[i] = c.observation(self.level, self._d, state)
            info = c.make_info(mask, extrinsic, raw, self._d["max_candidates"])
            infos = self._add_info(infos, info, i)
            r = reward if self.reward_kind == "intrinsic" else extrinsic
            if rewards is not None:
                rewards[i] = r
                terms[i] = terminated
                truncs[i] = truncated
        return infos

    def _resets(self, idx):
        return [(i, *self._draw(i)) for i in idx]

    def _exchange(self, resets, acts):
        """Runs the commands; a reset whose episode ends before its first
        decision (a start inside the goal radius) is drawn again."""
        replies = dict(self._native.exchange(resets, acts))
        for _ in range(20):
            again = [i for i, *_ in resets if replies[i][4] or replies[i][5]]
            if not again:
                break
            resets = self._resets(again)
            replies.update(dict(self._native.exchange(resets, [])))
        return sorted(replies.items())

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError("TopoNavVectorEnv.reset takes no options")
        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple)) else [seed + i for i in range(self.num_envs)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} envs")
            self._rngs = [np.random.default_rng(s) for s in seeds]
        obs_list = [None] * self.num_envs
        infos: dict = {}
        replies = self._exchange(self._resets(range(self.num_envs)), [])
        infos = self._collect(replies, None, None, None, infos, obs_list)
        self._autoreset[:] = False
        self._started = True
        obs = concatenate(
            self.single_observation_space,
            obs_list,
            create_empty_array(self.single_observation_space, self.num_envs),
        )
        return obs, infos

    def step(self, actions):
        if not self._started:
            raise RuntimeError("step() before reset()")
        actions = np.asarray(actions).reshape(self.num_envs)
        resets = self._resets([i for i in range(self.num_envs) if self._autoreset[i]])
        acts = [(i, int(actions[i])) for i in range(self.num_envs) if not self._autoreset[i]]
        for i, a in acts:
            if not 0 <= a < self.single_action_space.n:
                raise ValueError(f"action {a} of env {i} outside Discrete({self.single_action_space.n})")
        replies = self._exchange(resets, acts)
        obs_list = [None] * self.num_envs
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terms = np.zeros(self.num_envs, dtype=bool)
        truncs = np.zeros(self.num_envs, dtype=bool)
        infos: dict = {}
        infos = self._collect(replies, rewards, terms, truncs, infos, obs_list)
        for i, *_ in resets:
            rewards[i], terms[i], truncs[i] = 0.0, False, False
        self._autoreset = terms | truncs
        obs = concatenate(
            self.single_observation_space,
            obs_list,
            create_empty_array(self.single_observation_space, self.num_envs),
        )
        return obs, rewards, terms, truncs, infos

    def close_extras(self, **kwargs):
        self._native = None
