"""The native vector env: the same episodes as single environments with
seeds s + i, next-step autoreset, and Gymnasium's make_vec entry point."""

import gymnasium as gym
import numpy as np
import pytest

import toponav


def policy(mask_row, t):
    allowed = np.flatnonzero(mask_row)
    return int(allowed[t % len(allowed)])


@pytest.mark.parametrize("level", ["low", "high"])
def test_vector_env_equals_single_envs(level):
    n, seed, steps = 3, 11, 60
    venv = toponav.TopoNavVectorEnv(num_envs=n, level=level, scenario="open")
    obs, infos = venv.reset(seed=seed)
    singles = [toponav.TopoNavEnv(level=level, scenario="open") for _ in range(n)]
    sobs = [e.reset(seed=seed + i) for i, e in enumerate(singles)]
    key = "scan" if level == "low" else None

    def part(o, i=None):
        o = o[key] if key else o
        return o if i is None else o[i]

    for i in range(n):
        assert np.array_equal(part(obs, i), part(sobs[i][0]))
    masks = infos["action_mask"]
    smasks = [s[1]["action_mask"] for s in sobs]
    done_single = [False] * n
    ended = 0
    for t in range(steps):
        actions = np.array([policy(masks[i], t) for i in range(n)])
        obs, rew, term, trunc, infos = venv.step(actions)
        masks = infos["action_mask"]
        for i, e in enumerate(singles):
            if done_single[i]:
                # Next-step autoreset: the vector env reset env i, reward 0.
                assert rew[i] == 0.0 and not term[i] and not trunc[i]
                done_single[i] = False
                o, info = e.reset()
                smasks[i] = info["action_mask"]
                assert np.array_equal(part(obs, i), part(o))
                continue
            assert actions[i] == policy(smasks[i], t)
            o, r, te, tr, info = e.step(int(actions[i]))
            smasks[i] = info["action_mask"]
            assert np.array_equal(part(obs, i), part(o)), (t, i)
            assert rew[i] == r and term[i] == te and trunc[i] == tr
            if te or tr:
                done_single[i] = True
                ended += 1
    assert obs[key].shape == (n, 24) if key else obs.shape[0] == n
    if level == "high":
        assert ended >= 1, "high-level episodes are short: some must end (autoreset exercised)"


def test_make_vec_uses_the_native_vector_env():
    venv = gym.make_vec("TopoNav/Open-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, toponav.TopoNavVectorEnv)
    obs, _ = venv.reset(seed=0)
    assert obs["scan"].shape == (2, 24)
    obs, r, te, tr, info = venv.step(venv.action_space.sample())
    assert r.shape == (2,) and info["action_mask"].shape == (2, 7)
    venv.close()


def test_vector_env_seeds_are_reproducible():
    a = toponav.TopoNavVectorEnv(num_envs=2)
    b = toponav.TopoNavVectorEnv(num_envs=2)
    oa, _ = a.reset(seed=[4, 9])
    ob, _ = b.reset(seed=[4, 9])
    assert all(np.array_equal(oa[k], ob[k]) for k in oa)
    with pytest.raises(ValueError, match="3 seeds for 2 envs"):
        a.reset(seed=[1, 2, 3])
