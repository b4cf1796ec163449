#!/usr/bin/env python3
"""Cumulative averages of tau21* over the paper's run length, from t = 0
(Babic eq 16, warm-up included, as the paper averaged), next to partflow's
long-run averages and the averages of each third of the run: shows which
points had not reached steady state within the paper's run length.

usage: babic1990_paper_length.py VALIDATION_DIR   (the --out of partflow validate babic1990)
"""
import json
import os
import sys

import h5py
import numpy as np

root = sys.argv[1]
with open(os.path.join(root, "results.json")) as f:
    results = json.load(f)
ref = {}
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "reference", "babic1990_tables.csv")) as f:
    rows = [l for l in f if not l.startswith("#")]
head = rows[0].strip().split(",")
for line in rows[1:]:
    v = dict(zip(head, map(float, line.strip().split(","))))
    ref[(v["B"], v["C"])] = v
print("| B | C | friction limit | paper tau21* | partflow (long run) | cumulative from t = 0 at the paper's length | ratio | thirds of the long run |")
print("|---|---|---|---|---|---|---|---|")
for c in results["cases"]:
    if not c["ok"]:
        continue
    B, C = c["B"], c["C"]
    p = ref[(B, C)]
    with h5py.File(os.path.join(c["dir"], "timeseries.h5"), "r") as f:
        step = f["timeseries/step"][()]
        x = f["timeseries/stress.inertial.xy"][()]
    n = max(1, np.searchsorted(step, p["steps_k"] * 1000))
    cum = x[:n].mean()
    thirds = [x[i * len(x) // 3:(i + 1) * len(x) // 3].mean() for i in range(3)]
    ours = c["summary"]["stress"]["inertial"]["xy"]["mean"]
    print(f"| {B:g} | {C:.3f} | {c['friction_limit']} | {p['tau21']:.3g} | {ours:.3g} | {cum:.3g} | {cum / p['tau21']:.2f} | "
          + " ".join(f"{t:.3g}" for t in thirds) + " |")
