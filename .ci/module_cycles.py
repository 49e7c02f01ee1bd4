#!/usr/bin/env python3
"""Lists cycles between the top-level modules of each crate.

A top-level module is a file or folder directly under `src/`. Module A
depends on B when code in A (comments and `#[cfg(test)]` parts left out)
names `crate::B` or a name `lib.rs` re-exports from B. A cycle is a
strongly connected set of two or more modules. Issue 18 asks for none;
this is the measurement, not yet a CI gate (cycles remain, see the output).

    python3 .ci/module_cycles.py            # every crate under crates/
    python3 .ci/module_cycles.py crates/toponav-eval
"""
import os
import re
import sys


def module_graph(crate):
    src = os.path.join(crate, "src")
    deps = {}
    for dirpath, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(dirpath, f), src)
            top = rel.split(os.sep)[0].removesuffix(".rs")
            if top in ("lib", "main"):
                continue
            text = open(os.path.join(dirpath, f), encoding="utf-8").read()
            text = text.split("#[cfg(test)]")[0]
            text = "\n".join(l for l in text.split("\n") if not l.strip().startswith("//"))
            deps.setdefault(top, set()).update(re.findall(r"crate::([a-z_0-9]+)", text))
    lib = os.path.join(src, "lib.rs")
    alias = {}
    if os.path.exists(lib):
        for m, names in re.findall(r"pub use ([a-z_0-9]+)::\{?([^;]*)\}?;", open(lib).read()):
            for n in re.split(r"[,\s{}]+", names):
                if n:
                    alias[n] = m
    return {
        m: {alias.get(d, d) for d in ds if alias.get(d, d) in deps and alias.get(d, d) != m}
        for m, ds in deps.items()
    }


def cycles(graph):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def main():
    crates = sys.argv[1:] or sorted(
        os.path.join("crates", c) for c in os.listdir("crates") if os.path.isdir(os.path.join("crates", c))
    )
    total = 0
    for crate in crates:
        g = module_graph(crate)
        for comp in cycles(g):
            total += 1
            print(f"{crate}: cycle of {len(comp)} modules")
            for m in comp:
                print(f"    {m} -> {', '.join(sorted(g[m] & set(comp)))}")
    print(f"{total} cycle(s)")


if __name__ == "__main__":
    main()
