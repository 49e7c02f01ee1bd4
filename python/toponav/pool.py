"""An asynchronous pool of TopoNav environments in the style of EnvPool:
``send(actions, env_id)`` hands actions to some environments and returns at
once, ``recv()`` waits for the next ``batch_size`` environments that have
an answer ready, whichever they are, and says which (``info["env_id"]``).
The learner's work (a forward pass, a gradient step) runs while the Rust
threads step the other environments.

    pool = toponav.TopoNavEnvPool(num_envs=4, batch_size=2)
    pool.async_reset(seed=0)
    while training:
        obs, reward, terminated, truncated, info = pool.recv()
        pool.send(policy(obs), info["env_id"])

``reset(seed)`` resets every environment and returns all of them, ordered
by id; ``step(actions, env_id)`` is ``send`` then ``recv``. With
``batch_size == num_envs`` the pool is a synchronous vector env.

Autoreset as in EnvPool and Gymnasium's next-step mode: the ``send`` after
an environment's episode ended resets it (its action is ignored; the reply
has reward 0 and is neither terminated nor truncated).

Every environment's episode depends only on its own seed and actions, so
the order the replies arrive in never changes an episode: env i of a pool
seeded with s plays exactly the episodes of a single env seeded with s + i
given the same actions.

Observations and infos are rows of arrays allocated once; with
``copy=False`` ``recv`` returns views of them, valid until the next
``recv``.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import _common as c
from .vector import INFO_KEYS

__all__ = ["TopoNavEnvPool"]

_REDRAWS = 20


class TopoNavEnvPool:
    """``num_envs`` TopoNav environments (arguments as
    :class:`toponav.envs.TopoNavEnv`), ``batch_size`` returned per
    :meth:`recv` (default: all)."""

    def __init__(
        self,
        num_envs: int = 4,
        batch_size: Optional[int] = None,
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
        self.batch_size = self.num_envs if batch_size is None else int(batch_size)
        if not 1 <= self.batch_size <= self.num_envs:
            raise ValueError(f"batch_size {batch_size}: expected 1..num_envs ({self.num_envs})")
        self.copy = bool(copy)
        self._native, self._d, self._a, self._obs = self._c.native, self._c.d, self._c.a, self._c.obs
        self.single_observation_space = self._c.observation_space
        self.single_action_space = self._c.action_space
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._resetting = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        n = self.num_envs
        self._reward, self._term, self._trunc = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)

    def describe(self) -> dict:
        """Sizes and settings, as :meth:`toponav.envs.TopoNavEnv.describe`."""
        return dict(self._d)

    def _send_resets(self, ids) -> None:
        self._native.send_resets(self._c.resets(ids))
        self._resetting[list(ids)] = True

    def async_reset(self, seed=None) -> None:
        """Resets every environment without waiting; ``recv`` returns them
        as they are ready. ``seed``: env i's episode stream is seeded with
        seed + i (a list: one seed per env)."""
        if self._native.in_flight():
            raise RuntimeError("async_reset() with replies in flight: recv() them first")
        if seed is not None:
            self._c.seed(seed)
        self._send_resets(range(self.num_envs))
        self._ended[:] = False
        self._started = True

    def send(self, actions, env_id=None) -> None:
        """Hands ``actions[k]`` to env ``env_id[k]`` (default: every env, in
        id order) and returns at once. An env whose episode ended is reset
        instead."""
        if not self._started:
            raise RuntimeError("send() before reset() or async_reset()")
        ids = np.arange(self.num_envs, dtype=np.int64) if env_id is None else np.asarray(env_id, dtype=np.int64).reshape(-1)
        actions = np.asarray(actions).reshape(-1)
        if len(actions) != len(ids):
            raise ValueError(f"{len(actions)} actions for {len(ids)} env ids")
        if ids.size and (ids.min() < 0 or ids.max() >= self.num_envs):
            raise ValueError(f"env ids {ids.tolist()}: expected 0..{self.num_envs - 1}")
        ended = self._ended[ids]
        if ended.any():
            self._send_resets(ids[ended])
            ids, actions = ids[~ended], actions[~ended]
        self._native.send_actions(np.ascontiguousarray(ids), np.ascontiguousarray(actions, dtype=np.int64))

    def _take(self, k: int, by_id: bool) -> np.ndarray:
        """Receives ``k`` replies (``by_id``: all ``num_envs``, row = id);
        a reset whose episode ended before its first decision is drawn
        again, its row dropped and the next reply received in its place.
        Returns which rows answer a reset."""
        a = self._a
        self._native.recv(k, 0, by_id)
        ids = a["env_id"][:k].copy()
        was = self._resetting[ids].copy()
        for _ in range(_REDRAWS):
            bad = was & (a["terminated"][:k] | a["truncated"][:k])
            if not bad.any():
                break
            if by_id:
                self._send_resets(ids[bad])
                self._native.recv(int(bad.sum()), 0, True)
                continue
            good = ~bad
            g = int(good.sum())
            for arr in a.values():
                arr[:g] = arr[:k][good]
            was_kept = was[good]
            self._resetting[ids[good]] = False
            self._send_resets(ids[bad])
            self._native.recv(k - g, g, False)
            ids = a["env_id"][:k].copy()
            was = np.concatenate([was_kept, self._resetting[ids[g:]]])
        else:
            raise RuntimeError("episodes keep ending before their first decision; check the start/goal pairs")
        self._resetting[ids] = False
        return was

    def _result(self, k: int, was_reset: np.ndarray):
        a, cp = self._a, self.copy
        obs = self._obs.fill(a["state"], k)
        src = self._c.reward_column()
        r, te, tr = self._reward[:k], self._term[:k], self._trunc[:k]
        np.copyto(r, src[:k])
        np.copyto(te, a["terminated"][:k])
        np.copyto(tr, a["truncated"][:k])
        r[was_reset] = 0.0
        te[was_reset] = False
        tr[was_reset] = False
        ids = a["env_id"][:k]
        self._ended[ids] = te | tr
        info = {k_: (a[k_][:k].copy() if cp else a[k_][:k]) for k_ in INFO_KEYS}
        info["category"] = c.CATEGORY_NAMES[a["category"][:k]]
        info["env_id"] = ids.copy() if cp else ids
        if cp:
            return self._obs.copy(), r.copy(), te.copy(), tr.copy(), info
        return obs, r, te, tr, info

    def recv(self):
        """Waits for the next ``batch_size`` environments with a reply:
        ``(obs, reward, terminated, truncated, info)`` with one row each;
        ``info["env_id"]`` says whose."""
        if not self._started:
            raise RuntimeError("recv() before reset() or async_reset()")
        return self._result(self.batch_size, self._take(self.batch_size, False))

    def reset(self, seed=None):
        """Resets every environment and waits for all: ``(obs, info)``, row
        i is env i."""
        self.async_reset(seed)
        obs, _, _, _, info = self._result(self.num_envs, self._take(self.num_envs, True))
        return obs, info

    def step(self, actions, env_id=None):
        """``send(actions, env_id)`` then ``recv()``."""
        self.send(actions, env_id)
        return self.recv()

    def close(self) -> None:
        self._c = self._native = None
