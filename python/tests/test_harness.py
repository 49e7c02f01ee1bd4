"""A Python policy through the evaluation harness: its row lands in the
same results files beside built-in methods, and the harness's episodes are
the Gymnasium env's episodes (same world seed, pair, noise seed)."""

import csv
import json

import numpy as np
import pytest

import toponav
from _policies import first_allowed, steer


def test_python_policy_through_the_harness(tmp_path):
    rows = toponav.evaluate(
        steer,
        name="py-steer",
        level="low",
        methods=["dwa"],
        scenarios=["open"],
        episodes=4,
        seed=2_000_000,
        jobs=2,
        out=tmp_path,
    )
    assert [r["method"] for r in rows] == ["py-steer", "dwa"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["schema"] == 1 and len(results["rows"]) == 2
    assert "py-steer" in (tmp_path / "REPORT.md").read_text()
    with open(tmp_path / "episodes.csv") as f:
        eps = [r for r in csv.DictReader(f) if r["method"] == "py-steer"]
    assert len(eps) == 4
    assert any(e["success"] == "1" for e in eps), "steering reaches some goals"
    # The same episodes, run through the Gymnasium env.
    env = toponav.LowLevelEnv(scenario="open")
    for e in eps:
        ws, pair = int(e["world_seed"]), int(e["pair"])
        obs, info = env.reset(options={"world_seed": ws, "pair": pair, "episode_seed": ws * 1000 + pair})
        while True:
            obs, r, term, trunc, info = env.step(steer(obs, info))
            if term or trunc:
                break
        assert info["success"] == (e["success"] == "1"), e
        assert info["path_length_m"] == pytest.approx(float(e["path_length_m"]), abs=1e-3), e


def test_high_level_policy_and_errors(tmp_path):
    rows = toponav.evaluate(
        lambda obs, info: 0, name="py-goal-only", level="high", episodes=2, out=tmp_path
    )
    assert rows[0]["method"] == "py-goal-only" and rows[0]["episodes"] == 2

    def broken(obs, info):
        raise KeyError("oops")

    with pytest.raises(KeyError, match="oops"):
        toponav.evaluate(broken, name="py-broken", episodes=1, out=tmp_path / "b")
    with pytest.raises(ValueError, match="is taken"):
        toponav.evaluate(first_allowed, name="dwa", episodes=1, out=tmp_path / "c")
