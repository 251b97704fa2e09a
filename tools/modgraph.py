#!/usr/bin/env python3
"""Module import graph of src/: who names whom through `crate::` paths (use lines and inline)."""
import os, re, sys, collections
root = sys.argv[1] if len(sys.argv) > 1 else "src"
depth = int(sys.argv[2]) if len(sys.argv) > 2 else 1
mods = {}
for d, _, fs in os.walk(root):
    for f in fs:
        if f.endswith(".rs"):
            p = os.path.join(d, f)
            rel = os.path.relpath(p, root)[:-3]
            parts = rel.split(os.sep)
            if parts[-1] == "mod": parts = parts[:-1]
            mods[p] = parts
def key(parts): return "::".join(parts[:depth]) if parts else "lib"
edges = collections.defaultdict(set)
for p, parts in mods.items():
    if parts in (["main"],): continue
    src = open(p).read()
    src = re.sub(r"//[^\n]*", "", src)
    me = key(parts)
    # use crate::{a, b::c}
    for m in re.finditer(r"crate::\{([^}]*)\}", src):
        for item in m.group(1).split(","):
            item = item.strip()
            if item: edges[me].add(key(item.split("::")))
    for m in re.finditer(r"crate::([a-z_]+(?:::[a-z_]+)*)", src):
        edges[me].add(key(m.group(1).split("::")))
    if "super::" in src and len(parts) > 1:
        pass
for k in list(edges):
    edges[k].discard(k); edges[k].discard("lib"); edges[k].discard("Error"); edges[k].discard("Result")
    edges[k] = {e for e in edges[k] if e and e[0].islower()}
for k in sorted(edges):
    print(f"{k} -> {', '.join(sorted(edges[k]))}")
# cycles (SCCs)
index = {}; low = {}; st = []; on = set(); sccs = []; c = [0]
def sc(v):
    index[v] = low[v] = c[0]; c[0] += 1; st.append(v); on.add(v)
    for w in edges.get(v, ()):
        if w not in index: sc(w); low[v] = min(low[v], low[w])
        elif w in on: low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = st.pop(); on.discard(w); comp.append(w)
            if w == v: break
        if len(comp) > 1: sccs.append(sorted(comp))
sys.setrecursionlimit(10000)
for v in list(edges): 
    if v not in index: sc(v)
print("cycles:", sccs if sccs else "none")
