"""Small hand-written policies the tests share."""

import numpy as np

# The default motion primitives (v m/s, w rad/s), hdqn/config.rs.
PRIMITIVES = np.array(
    [[1.0, 0.0], [0.6, 0.6], [0.6, -0.6], [0.25, 1.2], [0.25, -1.2], [0.0, 1.2], [0.0, -1.2]]
)


def first_allowed(obs, info):
    """The first primitive (or slot) the mask allows."""
    return int(np.flatnonzero(info["action_mask"])[0])


def steer(obs, info):
    """Low level: the allowed primitive whose turn rate best matches the
    subgoal's bearing (from the observation's cos/sin), preferring speed."""
    bearing = np.arctan2(obs["subgoal"][3], obs["subgoal"][2])
    score = -np.abs(PRIMITIVES[:, 1] - np.clip(bearing, -1.2, 1.2)) + 0.3 * PRIMITIVES[:, 0]
    score[~info["action_mask"]] = -np.inf
    return int(np.argmax(score))
