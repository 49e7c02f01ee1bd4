#!/usr/bin/env python3
"""Fills fuzz/corpus/<target>/ with seed inputs made from the repository's
valid and malformed files (the loaders' tests and the binary's bad-input
corpus). Run from anywhere: `python3 fuzz/seed.py`. Existing corpus files
are kept (libFuzzer adds what it finds next to them)."""

import hashlib
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"


def put(target, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / hashlib.sha1(data).hexdigest()).write_bytes(data)


def files(pattern_dirs, suffixes):
    for d in pattern_dirs:
        p = ROOT / d
        if p.is_dir():
            for f in sorted(p.rglob("*")):
                if f.is_file() and f.suffix in suffixes:
                    yield f


MAP_DIRS = ["crates/toponav-rosmap/tests/data", "crates/toponav-cli/tests/data/bad/map"]
CONFIG_DIRS = ["configs", "crates/toponav-cli/tests/data", "assets"]
TOPOMAP_DIRS = ["crates/toponav-cli/tests/data/bad/topomap", "crates/toponav-map/tests"]


def main():
    n = {"rosmap_yaml_pgm": 0, "config_toml": 0, "topomap_json": 0}
    # rosmap_yaml_pgm: YAML bytes, NUL, PGM bytes of the image it names.
    for y in files(MAP_DIRS, {".yaml"}):
        yaml = y.read_bytes()
        m = re.search(rb"^image:\s*(\S+)", yaml, re.M)
        pgm = b""
        if m:
            img = y.parent / m.group(1).decode("utf-8", "replace").strip("'\"")
            if img.is_file():
                pgm = img.read_bytes()
        put("rosmap_yaml_pgm", yaml + b"\0" + pgm)
        n["rosmap_yaml_pgm"] += 1
    for t in files(CONFIG_DIRS, {".toml"}):
        put("config_toml", t.read_bytes())
        n["config_toml"] += 1
    for j in files(TOPOMAP_DIRS, {".json"}):
        put("topomap_json", j.read_bytes())
        n["topomap_json"] += 1
    for k, v in n.items():
        print(f"{k}: {v} seeds in {CORPUS / k}")


if __name__ == "__main__":
    main()
