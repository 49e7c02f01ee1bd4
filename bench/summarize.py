#!/usr/bin/env python3
"""Summaries of `bench/run`'s parts: raw JSON lines in, one results JSON out
(min / median / max over repetitions, ratios of medians), a table on stdout.

summarize.py learn|detector|rays|memory|eval RAW OUT
summarize.py train TRAIN_LOG_CSV OUT PROCESS_S STEPS SHIPPED_WEIGHTS_JSON
"""

import csv
import datetime
import json
import platform
import statistics
import subprocess
import sys


def cpu():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def commit():
    try:
        c = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        d = subprocess.run(["git", "status", "--porcelain"], capture_output=True, text=True).stdout.strip()
        return c + ("-dirty" if d else "")
    except OSError:
        return "unknown"


def header(name):
    try:
        import os
        cores = os.cpu_count()
    except Exception:
        cores = None
    return {"benchmark": name, "machine": {"cpu": cpu(), "cores": cores, "os": platform.platform(),
                                           "python": platform.python_version()},
            "commit": commit(), "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def stats(v):
    return {"min": min(v), "median": statistics.median(v), "max": max(v), "runs": v}


def rows(path):
    return [json.loads(line) for line in open(path) if line.startswith("{")]


def f3(s, fmt="{:.2f}"):
    return " / ".join(fmt.format(s[k]) for k in ("min", "median", "max"))


def side_by_side(kind, raw, out):
    rs = rows(raw)
    if kind == "learn":
        res = header("learn.updates_per_s: reference Q-network update vs PyTorch")
        res["work"] = ("MLP 64-256-256-7 (ReLU), batch 128, target forward on next states (no Double DQN), "
                       "Huber (delta 1), backward, grad-norm clip 10, Adam lr 1e-4; one thread, one core")
        metrics = [("updates_per_s", "updates/s", True), ("ms_per_update", "ms", False)]
    else:
        res = header("detector: forward and train step vs PyTorch")
        res["work"] = ("default detector (128x64 input, 16/32/64 residual stages with SkipInit, CBAM on the final map, "
                       "640 windows, 2x2 ROI max pooling, fc 256-64, P_ROI and box heads); forward_net_ms: network on all "
                       "640 windows; train_step_ms: 64 sampled windows, BCE + smooth-L1, backward (no optimiser step); "
                       "forward_ms (ours only): DetectorModel::detect with decoding and NMS; one thread, one core")
        metrics = [("forward_net_ms", "ms", False), ("train_step_ms", "ms", False), ("forward_ms", "ms", False)]
    res["repetitions"] = max(1, sum(r["peer"] == "toponav" for r in rs))
    res["versions"] = {r["peer"]: r["version"] for r in rs}
    res["metrics"] = {}
    print(f"{'metric':<16} {'toponav (min / median / max)':>30} {'pytorch (min / median / max)':>30} {'speed ratio':>11}")
    for m, unit, higher in metrics:
        e = {"unit": unit}
        for peer in ("toponav", "pytorch"):
            v = [r[m] for r in rs if r["peer"] == peer and m in r]
            if v:
                e[peer] = stats(v)
        if "toponav" in e and "pytorch" in e:
            a, b = e["toponav"]["median"], e["pytorch"]["median"]
            # >1 means we are faster.
            e["speed_ratio_median"] = a / b if higher else b / a
            ratios = [(x / y if higher else y / x) for x, y in zip(e["toponav"]["runs"], e["pytorch"]["runs"])]
            e["speed_ratio_per_rep"] = stats(ratios)
        res["metrics"][m] = e
        t = f3(e["toponav"]) if "toponav" in e else "-"
        p = f3(e["pytorch"]) if "pytorch" in e else "-"
        r = f"{e['speed_ratio_median']:.2f}x" if "speed_ratio_median" in e else "-"
        print(f"{m:<16} {t:>30} {p:>30} {r:>11}")
    json.dump(res, open(out, "w"), indent=2)
    print(f"(results: {out})", file=sys.stderr)


def svg_chart(points, path):
    """A small log-x line chart of M rays/s against obstacles (min-max band, median line)."""
    import math
    w, h, l, r, t, b = 560, 320, 60, 20, 20, 45
    xs = [math.log10(p[0]) for p in points]
    ymax = max(p[3] for p in points) * 1.15
    x0, x1 = min(xs), max(xs)
    X = lambda v: l + (math.log10(v) - x0) / (x1 - x0) * (w - l - r)
    Y = lambda v: h - b - v / ymax * (h - t - b)
    el = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
          f'<rect width="{w}" height="{h}" fill="white"/>',
          f'<line x1="{l}" y1="{h-b}" x2="{w-r}" y2="{h-b}" stroke="black"/>',
          f'<line x1="{l}" y1="{t}" x2="{l}" y2="{h-b}" stroke="black"/>']
    step = 5 if ymax > 20 else 2
    for k in range(0, int(ymax) + 1, step):
        el.append(f'<line x1="{l-4}" y1="{Y(k):.1f}" x2="{w-r}" y2="{Y(k):.1f}" stroke="#ddd"/>'
                  f'<text x="{l-8}" y="{Y(k)+4:.1f}" text-anchor="end">{k}</text>')
    for n, _, _, _ in points:
        el.append(f'<text x="{X(n):.1f}" y="{h-b+16}" text-anchor="middle">{n:,}</text>')
    band = " ".join(f"{X(p[0]):.1f},{Y(p[3]):.1f}" for p in points) + " " + \
        " ".join(f"{X(p[0]):.1f},{Y(p[1]):.1f}" for p in reversed(points))
    el.append(f'<polygon points="{band}" fill="#9ecae1" opacity="0.6"/>')
    el.append('<polyline fill="none" stroke="#08519c" stroke-width="2" points="' +
              " ".join(f"{X(p[0]):.1f},{Y(p[2]):.1f}" for p in points) + '"/>')
    for p in points:
        el.append(f'<circle cx="{X(p[0]):.1f}" cy="{Y(p[2]):.1f}" r="3" fill="#08519c"/>')
    if 15 < ymax:
        el.append(f'<line x1="{l}" y1="{Y(15):.1f}" x2="{w-r}" y2="{Y(15):.1f}" stroke="#d62728" stroke-dasharray="5,4"/>'
                  f'<text x="{w-r-4}" y="{Y(15)-5:.1f}" text-anchor="end" fill="#d62728">target 15 M</text>')
    el.append(f'<text x="{(l+w-r)/2}" y="{h-8}" text-anchor="middle">obstacles in a 200 m x 200 m world (log scale)</text>')
    el.append(f'<text x="14" y="{(t+h-b)/2}" text-anchor="middle" transform="rotate(-90 14 {(t+h-b)/2})">M rays/s, one core</text>')
    el.append("</svg>")
    open(path, "w").write("\n".join(el) + "\n")


def rays(raw, out):
    rs = rows(raw)
    res = header("lidar.rays_per_s against obstacle count")
    r0 = rs[0]
    res["work"] = (f"random_circles(200 m, N, seed 2), default LiDAR ({r0['beams']} beams, {r0['range_m']} m, noise on), "
                   f"{r0['scans']} scans over 256 free poses per run, one thread, one core")
    sizes = sorted({r["obstacles"] for r in rs})
    res["repetitions"] = sum(r["obstacles"] == sizes[0] for r in rs)
    res["sizes"] = {}
    pts = []
    print(f"{'obstacles':>9}  {'M rays/s (min / median / max)':>30}  {'hit fraction':>12}")
    for n in sizes:
        v = [r["rays_per_s"] for r in rs if r["obstacles"] == n]
        hit = statistics.median(r["hit_fraction"] for r in rs if r["obstacles"] == n)
        res["sizes"][str(n)] = {"rays_per_s": stats(v), "hit_fraction": hit}
        s = stats([x / 1e6 for x in v])
        pts.append((n, s["min"], s["median"], s["max"]))
        print(f"{n:>9}  {f3(s):>30}  {hit:>12.3f}")
    med = [p[2] for p in pts]
    res["max_over_min_of_medians"] = max(med) / min(med)
    res["target"] = ">= 15 M rays/s at 5,000 obstacles, flat growth"
    json.dump(res, open(out, "w"), indent=2)
    svg = out[:-5] + ".svg" if out.endswith(".json") else out + ".svg"
    svg_chart(pts, svg)
    print(f"(results: {out}, chart: {svg})", file=sys.stderr)


def memory(raw, out):
    r = rows(raw)[0]
    res = header("memory of a 100,000-node topological map")
    res.update(r)
    json.dump(res, open(out, "w"), indent=2)
    print(f"map of {r['nodes']:,} nodes / {r['edges']:,} edges: RSS {r['rss_before_kib']/1024:.1f} -> "
          f"{r['rss_after_kib']/1024:.1f} MiB, {r['bytes_per_node']:.0f} bytes per node")


def evals(raw, out):
    rs = rows(raw)
    res = header("toponav eval --quick: --jobs 1 vs --jobs 2")
    res["command"] = "toponav eval --quick --jobs J --out TMP (not pinned; the machine may be shared)"
    res["runs"] = rs
    by = {}
    for j in (1, 2):
        v = [r for r in rs if r["jobs"] == j]
        if v:
            by[j] = {"episodes_per_s": stats([r["episodes_per_s"] for r in v]),
                     "wall_time_s": stats([r["wall_time_s"] for r in v]),
                     "process_s": stats([r["process_s"] for r in v]),
                     "max_rss_kib": stats([r["max_rss_kib"] for r in v if r["max_rss_kib"]])
                     if any(r["max_rss_kib"] for r in v) else None,
                     "episodes": v[0]["episodes_run"]}
    res["jobs"] = {str(k): v for k, v in by.items()}
    if 1 in by and 2 in by:
        res["speedup_median"] = by[2]["episodes_per_s"]["median"] / by[1]["episodes_per_s"]["median"]
        res["speedup_process_median"] = by[1]["process_s"]["median"] / by[2]["process_s"]["median"]
    json.dump(res, open(out, "w"), indent=2)
    for j, v in by.items():
        rss = f", peak RSS {v['max_rss_kib']['max']/1024:.0f} MiB" if v["max_rss_kib"] else ""
        print(f"--jobs {j}: {v['episodes']} episodes, {f3(v['episodes_per_s'])} episodes/s (min / median / max), "
              f"run_info wall {v['wall_time_s']['median']:.1f} s, process {v['process_s']['median']:.1f} s{rss}")
    if "speedup_median" in res:
        print(f"speed-up (episodes/s, median): {res['speedup_median']:.2f}x; process time: {res['speedup_process_median']:.2f}x")


def train(log, out, process_s, steps, shipped):
    rows_ = list(csv.DictReader(open(log)))
    last = rows_[-1]
    env_steps, wall = int(last["env_steps"]), float(last["wall_s"])
    res = header("toponav train throughput")
    res["command"] = f"toponav train --steps {steps} --out TMP (defaults otherwise; not pinned)"
    res["episodes"] = len(rows_)
    res["env_steps"] = env_steps
    res["train_wall_s"] = wall
    res["env_steps_per_s"] = env_steps / wall
    res["process_s"] = float(process_s)
    res["note"] = ("train_wall_s is the last training episode's wall_s in train_log.csv (before the closing validation "
                   "and checkpoint); process_s includes them")
    try:
        w = json.load(open(shipped))
        res["shipped_toponav"] = {k: w.get(k) for k in ("steps", "wall_time_s", "commit", "command", "episodes", "best_at_steps")}
        res["shipped_toponav"]["env_steps_per_s"] = w["steps"] / w["wall_time_s"]
    except (OSError, KeyError, ValueError, ZeroDivisionError):
        pass
    json.dump(res, open(out, "w"), indent=2)
    print(f"toponav train: {env_steps:,} env steps in {wall:.1f} s = {env_steps / wall:,.0f} steps/s "
          f"({len(rows_)} episodes; whole process {float(process_s):.1f} s)")
    if "shipped_toponav" in res:
        s = res["shipped_toponav"]
        print(f"shipped toponav weights: {s['steps']:,} steps in {s['wall_time_s']:.1f} s = {s['env_steps_per_s']:,.0f} steps/s "
              f"(their weights.json)")


def main():
    kind = sys.argv[1]
    if kind in ("learn", "detector"):
        side_by_side(kind, sys.argv[2], sys.argv[3])
    elif kind == "rays":
        rays(sys.argv[2], sys.argv[3])
    elif kind == "memory":
        memory(sys.argv[2], sys.argv[3])
    elif kind == "eval":
        evals(sys.argv[2], sys.argv[3])
    elif kind == "train":
        train(*sys.argv[2:7])
    else:
        sys.exit(f"summarize.py: unknown kind {kind}")


if __name__ == "__main__":
    main()
