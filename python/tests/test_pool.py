"""The asynchronous pool (send/recv), the vector env's buffers, the oracle
detector and the SB3 VecEnv: every copy plays the episodes of a single env
seeded s + i given the same actions, whatever order replies arrive in."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import toponav


def policy(mask_row, t):
    allowed = np.flatnonzero(mask_row)
    return int(allowed[(t * 3 + 1) % len(allowed)])


@pytest.mark.parametrize("level", ["low", "high"])
def test_pool_copies_equal_single_envs(level):
    n, batch, seed, rounds = 4, 2, 5, 80
    pool = toponav.TopoNavEnvPool(num_envs=n, batch_size=batch, level=level)
    singles = [toponav.TopoNavEnv(level=level) for _ in range(n)]
    pool.async_reset(seed=seed)
    key = "scan" if level == "low" else None
    part = (lambda o: o[key]) if key else (lambda o: o)
    expect = [e.reset(seed=seed + i) for i, e in enumerate(singles)]  # (obs, info) each
    pending_reset = [False] * n
    t_of = [0] * n
    seen, ended = set(), 0
    for _ in range(rounds):
        obs, rew, term, trunc, info = pool.recv()
        ids = info["env_id"]
        assert len(ids) == batch and len(set(ids.tolist())) == batch
        actions = []
        for row, i in enumerate(ids):
            seen.add(int(i))
            eobs, einfo = expect[i][0], expect[i][-1]
            assert np.array_equal(part(obs)[row], part(eobs)), (i, t_of[i])
            assert np.array_equal(info["action_mask"][row], einfo["action_mask"])
            if len(expect[i]) == 5:
                assert rew[row] == expect[i][1] and term[row] == expect[i][2] and trunc[row] == expect[i][3]
            a = policy(info["action_mask"][row], t_of[i])
            t_of[i] += 1
            actions.append(a)
            if pending_reset[i]:
                # Next-step autoreset: this send resets env i.
                expect[i] = singles[i].reset()
                expect[i] = (expect[i][0], 0.0, False, False, expect[i][1])
                pending_reset[i] = False
            else:
                expect[i] = singles[i].step(a)
                if expect[i][2] or expect[i][3]:
                    pending_reset[i] = True
                    ended += 1
        pool.send(np.array(actions), ids)
    assert seen == set(range(n)), "every copy must answer some time"
    if level == "high":
        assert ended >= 1, "high-level episodes are short: autoreset must be exercised"


def test_pool_rejects_bad_calls():
    pool = toponav.TopoNavEnvPool(num_envs=2, batch_size=1)
    with pytest.raises(RuntimeError, match="before reset"):
        pool.recv()
    obs, info = pool.reset(seed=0)
    assert obs["scan"].shape == (2, 24) and list(info["env_id"]) == [0, 1]
    with pytest.raises(ValueError, match=r"outside Discrete\(7\)"):
        pool.send([9], [0])
    with pytest.raises(ValueError, match="expected 0..1"):
        pool.send([0], [5])
    pool.send([0], [0])
    with pytest.raises(ValueError, match="already has a command in flight"):
        pool.send([1], [0])
    _, _, _, _, info = pool.recv()
    assert list(info["env_id"]) == [0]
    with pytest.raises(ValueError, match="batch_size 3"):
        toponav.TopoNavEnvPool(num_envs=2, batch_size=3)


def test_vector_env_buffers_are_reused_without_copy():
    venv = toponav.TopoNavVectorEnv(num_envs=2, copy=False)
    o1, _ = venv.reset(seed=1)
    scan1 = o1["scan"]
    o2, r, _, _, info = venv.step(np.zeros(2, dtype=np.int64))
    assert o2["scan"] is scan1, "copy=False returns the env's own buffers"
    copied = toponav.TopoNavVectorEnv(num_envs=2)
    c1, _ = copied.reset(seed=1)
    c2, cr, _, _, cinfo = copied.step(np.zeros(2, dtype=np.int64))
    assert c2["scan"] is not c1["scan"]
    assert np.array_equal(c2["scan"], o2["scan"]) and np.array_equal(cr, r)
    assert info["category"].tolist() == cinfo["category"].tolist()
    assert set(info) >= {"action_mask", "_action_mask", "candidates", "success", "sim_steps"}


def test_oracle_detector_is_marked_and_checks():
    env = toponav.TopoNavEnv(detector="oracle")
    d = env.describe()
    assert d["detector"] == "oracle" and d["deployable"] is False
    assert toponav.TopoNavEnv().describe()["deployable"] is True
    check_env(env, skip_render_check=True)
    with pytest.raises(ValueError, match="detector `cnn2`"):
        toponav.TopoNavEnv(detector="cnn2")
    # The oracle sees ground truth, the CNN an image: the episodes differ
    # (same seed, same actions), while both run.
    a, b = toponav.TopoNavEnv(level="high"), toponav.TopoNavEnv(level="high", detector="oracle")
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    diff = not np.array_equal(oa, ob)
    for _ in range(10):
        ra, rb = a.step(0), b.step(0)
        diff |= not np.array_equal(ra[0], rb[0])
        if ra[2] or ra[3] or rb[2] or rb[3]:
            break
    assert diff


def test_sb3_vec_env_matches_single_envs():
    pytest.importorskip("stable_baselines3")
    from toponav.sb3 import TopoNavSB3VecEnv

    n, seed = 2, 7
    venv = TopoNavSB3VecEnv(num_envs=n, level="high")
    venv.seed(seed)
    obs = venv.reset()
    singles = [toponav.TopoNavEnv(level="high") for _ in range(n)]
    sobs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    assert all(np.array_equal(obs[i], sobs[i]) for i in range(n))
    ends = 0
    for t in range(40):
        masks = venv.env_method("action_masks")
        acts = np.array([policy(m, t) for m in masks])
        obs, rew, dones, infos = venv.step(acts)
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(int(acts[i]))
            assert np.isclose(rew[i], r) and dones[i] == (te or tr)
            if te or tr:
                ends += 1
                assert np.array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["TimeLimit.truncated"] == (tr and not te)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o), (t, i)
    assert ends >= 1


@pytest.mark.parametrize("make", ["pool", "vector"])
def test_a_pair_inside_the_goal_radius_is_a_clear_error(make):
    # A start/goal pair that tests nothing is refused by the world check,
    # raised from whichever copy hit it, naming the field.
    kw = dict(scenario=None, map_yaml=toponav.TURTLEBOT3_WORLD, start=(-2.0, -0.5, 0.0), goal=(-2.0, -0.5))
    if make == "pool":
        env = toponav.TopoNavEnvPool(num_envs=2, batch_size=1, **kw)
        env.async_reset(seed=0)
        call = env.recv
    else:
        env = toponav.TopoNavVectorEnv(num_envs=2, **kw)
        call = lambda: env.reset(seed=0)  # noqa: E731
    with pytest.raises(RuntimeError, match=r"env \d: .*sim.episode.goal_radius"):
        call()
