#!/usr/bin/env python3
"""Model and set-up variants at the disputed points of the Babic (1990)
validation (docs/validation/babic1990.md): which choice in Babic's model or
set-up explains the gap between the paper and an independent code there?

usage: babic1990_variants.py PARTFLOW_BINARY OUT_DIR [--jobs 2] [--length 3]
Prints a markdown table; each run is an ordinary `partflow run`.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess

POINTS = [  # (B, C, paper steps) from Tables 2-3 and the paper's tau21*, tau11*, tau22*, c
    (0.01, 0.70, 300000, (2.80, 5.46, 6.06, 0.525)),
    (0.01, 0.85, 500000, (13.85, 18.16, 63.43, 1.927)),
    (0.0707, 0.80, 50000, (2.16, 4.78, 5.87, 2.40)),
]
VARIANTS = [
    ("A22 (paper): elastic limit", []),
    ("total-force limit", ["contact.friction_limit=total"]),
    ("elastic + incremental F_n (eq 4)", ["contact.normal_spring=incremental"]),
    ("elastic + no tensile F_n", ["contact.tensile_normal_force=false"]),
    ("elastic + incremental + no tensile", ["contact.normal_spring=incremental", "contact.tensile_normal_force=false"]),
    ("elastic + square cell", ["system.aspect=[1.0,1.0]"]),
]


def run(binary, out, B, C, steps, sets):
    os.makedirs(out, exist_ok=True)
    case = os.path.join(out, "case.toml")
    with open(case, "w") as f:
        f.write(f"""[system]
dimension = 2
particles = 30
solid_fraction = {C}
[contact]
B = {B}
restitution = 0.8
friction = 0.5
tangential_stiffness_ratio = 0.8
[run]
steps = {steps}
warmup_strain = {0.1 * steps * 0.0445 * B}
initial = "hexagonal"
""")
    args = [binary, "run", case, "--quiet", "--force", "--threads", "1", "--out", out]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("out")
    ap.add_argument("--jobs", type=int, default=os.cpu_count())
    ap.add_argument("--length", type=float, default=3.0, help="run length as a multiple of the paper's")
    a = ap.parse_args()
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for B, C, steps, _ in POINTS:
            for k, (name, sets) in enumerate(VARIANTS):
                # B = 0.0707 runs are short: 10x the paper's to bring the error down.
                n = int(steps * (10 if B > 0.05 else a.length))
                out = os.path.join(a.out, f"B{B}_C{C}_v{k}")
                jobs[(B, C, k)] = pool.submit(run, a.binary, out, B, C, n, sets)
    print("| B | C | variant | tau21* | tau11* | tau22* | c |")
    print("|---|---|---|---|---|---|---|")
    for B, C, steps, paper in POINTS:
        print(f"| {B} | {C} | **paper** | {paper[0]} | {paper[1]} | {paper[2]} | {paper[3]} |")
        for k, (name, _) in enumerate(VARIANTS):
            s = jobs[(B, C, k)].result()
            cells = []
            for (key, p) in zip(["xy", "xx", "yy"], paper):
                v = s["stress"]["inertial"][key]
                cells.append(f"{v['mean']:.3g} +- {v['stderr']:.2g} ({v['mean'] / p:.2f})")
            c = s["coordination_number"]
            cells.append(f"{c['mean']:.3g} ({c['mean'] / paper[3]:.2f})")
            print(f"| {B} | {C} | {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
