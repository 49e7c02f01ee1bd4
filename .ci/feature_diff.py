#!/usr/bin/env python3
"""Which crates get other features in the adapters' builds than in the default one.

`cargo test --release` (default members) compiles each dependency once, with
the union of the features asked for. The later steps of `.ci/run` build the
ROS 2 node and the Python extension; a shared dependency with another
feature set there is compiled again, and so is every toponav crate above it.
This prints, for each adapter build, the crates whose features differ from
the default build's (proc macros left out). An empty list is the goal; the
fix is a feature-unification entry in crates/toponav-eval/Cargo.toml.

Usage: python3 .ci/feature_diff.py   (from the repository root; runs `cargo tree`)
"""
import subprocess
import sys

BUILDS = [
    ["-p", "toponav-ros2"],
    ["-p", "toponav-ros2", "--no-default-features", "--features", "humble"],
    ["-p", "toponav-py", "--features", "toponav-py/extension-module"],
]


def features(args):
    cmd = ["cargo", "tree", "-e", "normal,dev", "-f", "{p}|{f}", "--prefix", "none"] + args
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    found = {}
    for line in out.splitlines():
        if "|" not in line:
            continue
        pkg, feats = line.split("|", 1)
        pkg = pkg.replace(" (*)", "").strip()
        if "proc-macro" in pkg or "(/" in pkg:
            continue
        feats = {f.strip() for f in feats.replace(" (*)", "").split(",") if f.strip()}
        found.setdefault(pkg, set()).update(feats)
    return found


def main():
    base = features([])
    differs = 0
    for args in BUILDS:
        other = features(args)
        print("==", " ".join(args))
        for pkg in sorted(set(base) & set(other)):
            if base[pkg] != other[pkg]:
                differs += 1
                print(f"  {pkg}: default only {sorted(base[pkg] - other[pkg])}, "
                      f"this build only {sorted(other[pkg] - base[pkg])}")
    return 1 if differs else 0


if __name__ == "__main__":
    sys.exit(main())
