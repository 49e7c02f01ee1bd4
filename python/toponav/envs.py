"""The two levels of TopoNav's hierarchy as Gymnasium environments.

Both run the Rust simulator and the trained h-DQN agent of ``method``
(default ``toponav``) with one level handed to you; everything else (the
topological map, the CNN + CBAM landmark detector, the candidates, the DWA
safety shield, the reward terms) is the agent's own, exactly as in
``toponav eval``.

``LowLevelEnv``: you are the sub-controller. Every step is one decision
(0.3 s of simulated time): pick one of the 7 motion primitives
(``describe()["primitives"]``: (v m/s, w rad/s) pairs). The trained
meta-controller picks the subgoals. Reward (``reward="intrinsic"``): the
sub-controller's intrinsic reward of the decision (progress toward the
subgoal, reach bonus, step cost, collision penalty ``r_ob``).

``HighLevelEnv``: you are the meta-controller. Every step is one option:
pick a candidate slot (goal, landmarks, frontier nodes, generated
subgoals, free directions; ``info["action_mask"]`` says which slots hold
one); the trained sub-controller drives until the subgoal is reached, the
option times out or stalls. Reward (``reward="intrinsic"``): the
meta-controller's shaped reward over the option, undiscounted
(``info["option_decisions"]`` says how many decisions it spanned, for an
SMDP discount).

``reward="extrinsic"``: the simulator's sparse reward instead (1 when the
goal is reached, else 0), the paper's sparse-reward setting.

An episode ends when the robot reaches the goal (``terminated``) or at
the time limit (``truncated``). A primitive the DWA shield forbids is
replaced by the first allowed one (as the agent itself does), a slot
without a candidate by slot 0 (the goal); ``action_masks()`` gives the
mask for masking-aware learners.

Seeding: ``reset(seed=s)`` seeds the episode stream; each reset draws a
world seed from ``split`` ("training" by default; "validation" and
"evaluation" are the other disjoint ranges: report numbers on evaluation
seeds only), a start/goal pair and a sensor-noise seed. ``options`` may
fix ``world_seed``, ``pair`` and ``episode_seed``: the same three give the
same episode as ``toponav eval``'s (episode seed = world seed * 1000 + pair).
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _common as c
from ._native import NativeEnv

__all__ = ["TopoNavEnv", "LowLevelEnv", "HighLevelEnv"]

_REDRAWS = 20


class TopoNavEnv(gym.Env):
    """One level of TopoNav's hierarchy (see the module documentation).

    Args:
        level: "low" (motion primitives) or "high" (subgoal slots).
        scenario: "open", "features" or "terrain" (built-in worlds), or None
            with ``map_yaml``.
        map_yaml: a ROS map_server YAML file (a real map): landmarks are placed
            and start/goal pairs sampled from the world seed, unless ``start``
            (x, y, theta; map frame, metres, radians) and ``goal`` (x, y) fix
            the one pair.
        method: the learned method whose trained weights run the other level
            ("toponav", "toponav-no-map", "toponav-no-attention"; for the low
            level also "toponav-no-hierarchy" and "dqn": then there is no
            meta-controller and the subgoal is the goal).
        split: the world-seed range episodes are drawn from.
        reward: "intrinsic" (the level's own reward) or "extrinsic" (sparse).
        config: a TOML file like ``toponav eval --config``'s.
        size: world side in metres (built-in scenarios).
        render_mode: None, or "rgb_array": ``render()`` returns the world from
            above (H x W x 3 uint8, longer side ``render_px``): the robot's
            path so far, start, goal and the subgoals of the pending decision
            (the low level: the active subgoal; the high level: every
            candidate), drawn by the renderer of ``episode.png``.
        render_px: longer side of the pictures, pixels.
        detector: None (the method's own detector: the CNN with CBAM for
            ``toponav``) or "oracle": the simulator's ground-truth
            detections with noise, as the ``dqn`` and classical baselines
            get them. Fast, for prototyping: NOT deployable (no robot
            has an oracle), and results with it are not TopoNav's.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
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
        render_mode: Optional[str] = None,
        render_px: int = 400,
        detector: Optional[str] = None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.render_mode = render_mode
        self.level, kw = c.checked_args(
            level, scenario, map_yaml, start, goal, method, split, reward, config, size
        )
        self.split = split
        self.reward_kind = reward
        if render_mode is not None:
            kw["render_px"] = int(render_px)
        self._native = NativeEnv(self.level, detector=detector, **kw)
        self._frame: Optional[np.ndarray] = None
        self._d = self._native.describe()
        self._pairs = 1 if start is not None else self._d["pairs_per_world"]
        self.observation_space = c.observation_space(self.level, self._d)
        self.action_space = spaces.Discrete(self._d["n_actions"])
        self._mask = np.ones(self._d["n_actions"], dtype=bool)
        self._running = False
        self.episode: Optional[tuple[int, int, int]] = None

    def describe(self) -> dict[str, Any]:
        """Sizes and settings (state_dim, parts, primitives, method, ...)."""
        return dict(self._d)

    def action_masks(self) -> np.ndarray:
        """Allowed actions now (sb3-contrib's MaskablePPO convention)."""
        return self._mask.copy()

    def _result(self, reply):
        state, mask, reward, extrinsic, terminated, truncated, raw = reply
        self._frame = raw.pop("frame", None)
        self._mask = mask.astype(bool)
        obs = c.observation(self.level, self._d, state)
        info = c.make_info(self._mask, extrinsic, raw, self._d["max_candidates"])
        r = reward if self.reward_kind == "intrinsic" else extrinsic
        return obs, float(r), bool(terminated), bool(truncated), info

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        fixed = {k: options.pop(k) for k in ("world_seed", "pair", "episode_seed") if k in options}
        if options:
            raise ValueError(f"unknown reset options: {', '.join(sorted(options))}")
        for _ in range(_REDRAWS):
            ws, pair, es = c.draw_episode(self.np_random, self.split, self._pairs)
            ws = int(fixed.get("world_seed", ws))
            pair = int(fixed.get("pair", pair))
            es = int(fixed.get("episode_seed", es))
            obs, _, terminated, truncated, info = self._result(self._native.reset(ws, pair, es))
            self.episode = (ws, pair, es)
            if not (terminated or truncated):
                self._running = True
                info["episode"] = {"world_seed": ws, "pair": pair, "episode_seed": es}
                return obs, info
            if fixed:
                break
        raise RuntimeError(
            f"episode {self.episode} ended before its first decision; pick another"
        )

    def step(self, action):
        if not self._running:
            raise RuntimeError("step() before reset() or after the episode ended; call reset()")
        a = int(action)
        if not 0 <= a < self.action_space.n:
            raise ValueError(f"action {action!r} outside Discrete({self.action_space.n})")
        out = self._result(self._native.step(a))
        if out[2] or out[3]:
            self._running = False
        return out

    def render(self):
        """The latest picture (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None:
            return None
        return None if self._frame is None else self._frame.copy()

    def close(self):
        self._native = None
        super().close()


class LowLevelEnv(TopoNavEnv):
    """You are the sub-controller (see the module documentation)."""

    def __init__(self, **kwargs):
        super().__init__(level="low", **kwargs)


class HighLevelEnv(TopoNavEnv):
    """You are the meta-controller (see the module documentation)."""

    def __init__(self, **kwargs):
        super().__init__(level="high", **kwargs)
