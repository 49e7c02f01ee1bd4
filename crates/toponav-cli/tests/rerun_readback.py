"""Reads a `toponav run --rerun` recording with the Rerun Python SDK
(`rerun-sdk`, the version the README pins) and checks it against the
run's own files:

- the entity paths the README lists exist;
- one LiDAR frame per recorded control step (the rows of episode.json's
  trajectory: the start and every step);
- the map's node count at the last time equals topomap.json's;
- each reward series sums to episode.json's per-term sum.

    python rerun_readback.py RUN.rrd RUN_DIR
"""
import collections
import json
import math
import sys

from rerun.experimental import RrdReader

REQUIRED = [
    "/world/obstacles",
    "/world/goal",
    "/world/robot",
    "/world/robot/scan",
    "/world/path",
    "/world/odom/odometry",
    "/world/odom/map/nodes",
    "/world/odom/map/edges",
    "/world/odom/decision/candidates",
    "/world/odom/decision/chosen",
    "/world/robot/primitives",
    "/camera/image",
    "/camera/image/detections",
    "/log/decisions",
    "/log/events",
]


def rows(batch, column):
    """(sim_time, value) pairs of one column of a record batch."""
    names = batch.schema.names
    t = batch.column(names.index("sim_time")).to_pylist()
    v = batch.column(names.index(column)).to_pylist()
    return list(zip(t, v))


def main(rrd, run_dir):
    episode = json.load(open(f"{run_dir}/episode.json"))
    topomap = json.load(open(f"{run_dir}/topomap.json"))
    temporal = collections.Counter()
    seen = set()
    nodes = []
    rewards = collections.defaultdict(float)
    for chunk in RrdReader(rrd).stream():
        path = chunk.entity_path
        seen.add(path)
        if chunk.is_static:
            continue
        temporal[path] += chunk.num_rows
        batch = chunk.to_record_batch()
        if path == "/world/odom/map/nodes":
            nodes += rows(batch, "Points3D:positions")
        if path.startswith("/reward/"):
            for _, v in rows(batch, "Scalars:scalars"):
                rewards[path[len("/reward/"):]] += sum(v)
    missing = [p for p in REQUIRED if p not in seen]
    assert not missing, f"missing entities: {missing}"
    steps = len(episode["trajectory"])
    assert temporal["/world/robot/scan"] == steps, (temporal["/world/robot/scan"], steps)
    assert temporal["/world/robot"] == steps
    last = max(nodes, key=lambda r: r[0])
    assert len(last[1]) == len(topomap["nodes"]), (len(last[1]), len(topomap["nodes"]))
    terms = episode["reward_terms"]
    for name, total in terms.items():
        got = rewards.get(name, 0.0)
        assert math.isclose(got, total, rel_tol=1e-9, abs_tol=1e-9), (name, got, total)
    for name in rewards:
        assert name in terms, f"reward/{name} is not in episode.json"
    print(f"rerun read-back ok: {steps} scan frames, {len(last[1])} map nodes, {len(terms)} reward terms")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
