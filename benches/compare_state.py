#!/usr/bin/env python3
"""Compare two state files written by the profile probe (benches/probes/profile.rs): for each
quantity the largest deviation relative to the largest magnitude of that quantity, and the energy
channels one by one.
Usage: compare_state.py A B"""
import sys

def read(p):
    rows, energy = [], None
    for line in open(p):
        w = line.split()
        if w[0] == "energy":
            energy = [float(x) for x in w[1:]]
        else:
            rows.append([float(x) for x in w])
    return rows, energy

a, ea = read(sys.argv[1])
b, eb = read(sys.argv[2])
assert len(a) == len(b), "different particle counts"
groups = [("position", 0, 3), ("velocity", 3, 6), ("omega", 6, 9), ("orientation", 9, 13)]
identical = True
for name, lo, hi in groups:
    scale = max(abs(r[c]) for r in a for c in range(lo, hi)) or 1.0
    dev = max(abs(r[c] - s[c]) for r, s in zip(a, b) for c in range(lo, hi))
    identical &= dev == 0.0
    print(f"{name:12s} max |diff| / max |value| = {dev / scale:.3e}")
names = ["K_trans", "K_rot", "U_normal", "U_springs", "D_hyst", "D_damp", "D_slide", "D_roll",
         "D_twist", "D_stiff", "D_cap", "max_overlap"]
for n, x, y in zip(names, ea, eb):
    identical &= x == y
    if x != 0.0 or y != 0.0:
        print(f"{n:12s} {x: .16e} {y: .16e} rel {abs(x - y) / max(abs(x), abs(y)):.2e}")
print("bit-identical" if identical else "differs")
