#!/usr/bin/env python3
"""Figures of the Babic, Shen & Shen (1990) validation, in the manner of the
paper's figs 4-12: tau* vs C and tau* vs B for the three stress components,
and the coordination number c vs C, ours (with standard errors) against the
paper's Tables 1-3.

usage: plot_babic1990.py RESULTS_JSON REFERENCE_DIR FIGURE_DIR
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_table(path):
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(rows)]


def value(summary, dotted):
    node = summary
    for part in dotted.split("."):
        node = node.get(part, {}) if isinstance(node, dict) else {}
    return node.get("mean"), node.get("stderr")


def main():
    results_path, ref_dir, fig_dir = sys.argv[1:4]
    os.makedirs(fig_dir, exist_ok=True)
    with open(results_path) as f:
        results = json.load(f)
    paper = read_table(os.path.join(ref_dir, "babic1990_tables.csv"))
    cases = [c for c in results["cases"] if c["ok"]]
    limits = sorted({c["friction_limit"] for c in cases})
    Bs = sorted({r["B"] for r in paper})
    colors = {0.001: "tab:blue", 0.01: "tab:orange", 0.0707: "tab:green"}
    markers = {"elastic": "o", "total": "s"}
    stresses = [("stress.inertial.xy", "tau21", r"$\tau_{21}^*$"), ("stress.inertial.xx", "tau11", r"$\tau_{11}^*$"),
                ("stress.inertial.yy", "tau22", r"$\tau_{22}^*$"), ("coordination_number", "c", "$c$")]

    # tau* and c vs C, one panel per quantity (Babic figs 4, 6, 8 and 13).
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, (key, col, label) in zip(axes.flat, stresses):
        for B in Bs:
            rows = sorted([r for r in paper if r["B"] == B], key=lambda r: r["C"])
            ax.plot([r["C"] for r in rows], [r[col] for r in rows], "-", color=colors[B], lw=1,
                    label=f"paper B={B}")
            for lim in limits:
                cs = sorted([c for c in cases if c["B"] == B and c["friction_limit"] == lim], key=lambda c: c["C"])
                if not cs:
                    continue
                ys = [value(c["summary"], key) for c in cs]
                ax.errorbar([c["C"] for c in cs], [y[0] for y in ys], yerr=[y[1] or 0 for y in ys], fmt=markers[lim],
                            color=colors[B], mfc="none" if lim == "total" else colors[B], ms=5, capsize=2,
                            label=f"partflow B={B} ({lim})")
        ax.set_yscale("log")
        ax.set_xlabel("C")
        ax.set_ylabel(label)
    axes.flat[0].legend(fontsize=6)
    fig.suptitle("Babic, Shen & Shen (1990) Tables 1-3: lines paper, symbols partflow")
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "babic1990_vs_C.png"), dpi=120)

    # tau* vs B at fixed C (Babic figs 5, 7, 9).
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5))
    Cs = sorted({r["C"] for r in paper})
    cmap = plt.get_cmap("viridis")
    for ax, (key, col, label) in zip(axes, stresses[:3]):
        for k, C in enumerate(Cs):
            color = cmap(k / max(1, len(Cs) - 1))
            rows = sorted([r for r in paper if r["C"] == C], key=lambda r: r["B"])
            ax.plot([r["B"] for r in rows], [r[col] for r in rows], "-", color=color, lw=1)
            cs = sorted([c for c in cases if c["C"] == C and c["friction_limit"] == limits[0]], key=lambda c: c["B"])
            if cs:
                ys = [value(c["summary"], key) for c in cs]
                ax.errorbar([c["B"] for c in cs], [y[0] for y in ys], yerr=[y[1] or 0 for y in ys], fmt="o",
                            color=color, ms=4, capsize=2, label=f"C={C}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("B")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=6, ncol=2)
    fig.suptitle(f"tau* vs B: lines paper, symbols partflow (friction_limit = {limits[0]})")
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "babic1990_vs_B.png"), dpi=120)


if __name__ == "__main__":
    main()
