"""A Python policy through TopoNav's evaluation harness.

``evaluate(policy, ...)`` runs ``policy`` as one level of a trained
learned method (``toponav`` by default) on exactly the episodes of
``toponav eval`` (same world seeds, start/goal pairs, sensor noise, robot
and time limits), beside any built-in methods asked for, and writes the
same ``results.json``, ``episodes.csv`` and ``REPORT.md`` as ``toponav
eval`` (its sections, with paired significance tests of every method
against the policy, less the example pictures).

The policy is called as ``policy(obs, info) -> int`` with the observation
of :class:`toponav.envs.LowLevelEnv` (``level="low"``) or
:class:`toponav.envs.HighLevelEnv` (``level="high"``) and an info dict
holding ``action_mask`` (and the subgoal, pose, time, candidates).
"""

from __future__ import annotations

import json
import os
from typing import Callable, Iterable, Optional

import numpy as np

from . import _common as c
from ._native import describe_level
from ._native import evaluate as _evaluate

__all__ = ["evaluate"]


def evaluate(
    policy: Callable[[object, dict], int],
    *,
    name: str = "python-policy",
    level: str = "low",
    base: str = "toponav",
    methods: Iterable[str] = (),
    scenarios: Iterable[str] = ("open",),
    episodes: int = 10,
    seed: int = 2_000_000,
    jobs: int = 1,
    out=None,
    config=None,
    size: Optional[float] = None,
) -> list[dict]:
    """Evaluates ``policy`` as method ``name``; returns results.json's rows.

    Args:
        policy: ``policy(obs, info) -> action``.
        name: the method's row name (ASCII letters, digits, ``-_.``; not a
            built-in method's name).
        level: "low" (motion primitives) or "high" (subgoal slots).
        base: the learned method whose trained weights run the other level
            (and whose landmark detector is used).
        methods: built-in methods to run beside it ("toponav", "dwa", ...).
        scenarios: "open", "features", "terrain".
        episodes: per scenario and method (10 per world).
        seed: first world seed (evaluation seeds start at 2,000,000).
        jobs: worker threads (the policy itself runs one call at a time).
        out: folder for the run files (default ``runs/eval-python-NAME-SEED``).
    """
    lvl = c.level_name(level)
    scenarios = list(scenarios)
    d = describe_level(lvl, method=base, config=None if config is None else os.fspath(config), size=size)

    def call(state: np.ndarray, mask: np.ndarray, raw: dict) -> int:
        raw = dict(raw)
        raw.setdefault("candidates", [])
        raw.setdefault("subgoal", [0.0, 0.0])
        info = c.make_info(mask, 0.0, raw, d["max_candidates"])
        del info["extrinsic_reward"]
        return int(policy(c.observation(lvl, d, state), info))

    text = _evaluate(
        call,
        name,
        lvl,
        base=base,
        methods=list(methods),
        scenarios=scenarios,
        episodes=int(episodes),
        seed=int(seed),
        jobs=int(jobs),
        out=None if out is None else os.fspath(out),
        config=None if config is None else os.fspath(config),
        size=size,
    )
    return json.loads(text)
