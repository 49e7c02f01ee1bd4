"""TopoNav as Gymnasium environments, on the Rust simulator.

Importing the package registers:

- ``TopoNav/Open-v0``, ``TopoNav/Features-v0``, ``TopoNav/Terrain-v0``: the
  low level (you pick motion primitives; the trained meta-controller picks
  subgoals) on the paper's three scenarios;
- ``TopoNav/OpenHigh-v0``, ``TopoNav/FeaturesHigh-v0``,
  ``TopoNav/TerrainHigh-v0``: the high level (you pick subgoals; the trained
  sub-controller drives);
- ``TopoNav/Map-v0`` (pass ``map_yaml=``, a ROS map_server YAML file) and
  ``TopoNav/TurtleBot3World-v0`` (the TurtleBot3 world map shipped here),
  low level; ``level="high"`` for the other one.

Every id also makes a native vector env:
``gymnasium.make_vec(id, num_envs=4, vectorization_mode="vector_entry_point")``
(:class:`toponav.TopoNavVectorEnv`). :class:`toponav.TopoNavEnvPool` is the
asynchronous pool in the style of EnvPool (``send``/``recv``), and
``toponav.sb3.TopoNavSB3VecEnv`` a Stable-Baselines3 ``VecEnv`` over the
same threads.

Every class takes ``detector="oracle"``: the simulator's ground-truth
detections with noise instead of the CNN + CBAM detector, several times
faster, for prototyping only: it is **not deployable** (a robot has no
oracle; ``describe()["deployable"]`` is False), and numbers made with it
are not TopoNav's.

See :mod:`toponav.envs` for observations, actions, rewards and seeding, and
:func:`toponav.evaluate` to run a policy through the evaluation harness.
"""

from __future__ import annotations

import os

import gymnasium as gym

from ._native import __version__
from .envs import HighLevelEnv, LowLevelEnv, TopoNavEnv
from .harness import evaluate
from .pool import TopoNavEnvPool
from .vector import TopoNavVectorEnv

__all__ = [
    "TopoNavEnv",
    "LowLevelEnv",
    "HighLevelEnv",
    "TopoNavVectorEnv",
    "TopoNavEnvPool",
    "evaluate",
    "TURTLEBOT3_WORLD",
    "__version__",
]

#: The TurtleBot3 world map (ROBOTIS, Apache-2.0), shipped with the package.
TURTLEBOT3_WORLD = os.path.join(os.path.dirname(__file__), "maps", "turtlebot3_world", "map.yaml")


def _register() -> None:
    env_ep = "toponav.envs:TopoNavEnv"
    vec_ep = "toponav.vector:TopoNavVectorEnv"
    ids = {}
    for scenario in ("open", "features", "terrain"):
        name = scenario.capitalize()
        ids[f"TopoNav/{name}-v0"] = {"scenario": scenario, "level": "low"}
        ids[f"TopoNav/{name}High-v0"] = {"scenario": scenario, "level": "high"}
    ids["TopoNav/Map-v0"] = {"scenario": None, "level": "low"}
    ids["TopoNav/TurtleBot3World-v0"] = {
        "scenario": None,
        "map_yaml": TURTLEBOT3_WORLD,
        "level": "low",
    }
    for env_id, kwargs in ids.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=env_ep,
            vector_entry_point=vec_ep,
            kwargs=kwargs,
            disable_env_checker=False,
        )


_register()
