#!/usr/bin/env python3
"""Configuration picture of a 2D partflow run, in the style of Babic, Shen &
Shen (1990) figures 17 and 21: the disks drawn as circles in the periodic
cell and each contact force as a bar between the two centres whose width is
proportional to the magnitude of the force.

    python3 scripts/plot_configuration.py DIR [--snapshot K] [-o out.png]

DIR is a run directory written with output.snapshot_interval > 0 (it holds
snapshots.h5); a snapshot file (DIR/snapshots.h5 or DIR/snapshots/NNNNNN.h5)
may be given instead. K counts from 0; negative counts from the end
(default -1, the last snapshot). The PNG goes to DIR/configuration.png
unless -o is given. Needs h5py, numpy and matplotlib (docs/outputs.md).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402


def load_snapshot(path, k):
    """Return (name, dict of arrays, dict of attributes) of snapshot k."""
    if os.path.isdir(path):
        path = os.path.join(path, "snapshots.h5")
    if not os.path.exists(path):
        sys.exit(f"plot_configuration: {path}: no such file (run with --set output.snapshot_interval=... "
                 f"to write snapshots)")
    with h5py.File(path, "r") as f:
        if "snapshots" in f:
            names = sorted(f["snapshots"].keys())
            if not names:
                sys.exit(f"plot_configuration: {path}: holds no snapshots")
            if not -len(names) <= k < len(names):
                sys.exit(f"plot_configuration: --snapshot {k}: {path} holds {len(names)} snapshots "
                         f"(0..{len(names) - 1}, or negative from the end)")
            name = names[k]
            g = f["snapshots"][name]
        elif "snapshot" in f:
            name = os.path.splitext(os.path.basename(path))[0]
            g = f["snapshot"]
        else:
            sys.exit(f"plot_configuration: {path}: not a partflow snapshot file")
        data = {key: g[key][()] for key in g}
        attrs = {key: g.attrs[key] for key in g.attrs}
    return name, data, attrs


def image_shifts(lx, ly, offset):
    """Displacements of the 8 neighbouring Lees-Edwards images and the cell itself."""
    shifts = []
    for iy in (-1, 0, 1):
        for ix in (-1, 0, 1):
            shifts.append((ix * lx + iy * offset, iy * ly))
    return shifts


def bar_polygon(a, b, width):
    d = b - a
    length = np.hypot(d[0], d[1])
    if length == 0.0:
        return None
    n = np.array([-d[1], d[0]]) / length * (0.5 * width)
    return [a + n, b + n, b - n, a - n]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="run directory (or snapshots.h5 / snapshots/NNNNNN.h5)")
    ap.add_argument("--snapshot", type=int, default=-1, help="snapshot index, negative from the end (default -1)")
    ap.add_argument("-o", "--output", help="PNG to write (default DIR/configuration.png)")
    ap.add_argument("--max-width", type=float, default=0.25,
                    help="bar width of the largest force, in mean diameters (default 0.25)")
    ap.add_argument("--dpi", type=int, default=150)
    args = ap.parse_args()

    name, d, at = load_snapshot(args.dir, args.snapshot)
    if int(at["dimension"]) != 2:
        sys.exit(f"plot_configuration: snapshot {name} is {int(at['dimension'])}D; the picture is for 2D runs")
    lx, ly = (float(v) for v in at["box"][:2])
    offset = float(at["lees_edwards_offset"])
    pos = d["position"][:, :2]
    dia = d["diameter"]
    pairs = d["contact_pairs"].reshape(-1, 2)
    branch = d["contact_branch"].reshape(-1, 3)[:, :2]
    force = np.linalg.norm(d["contact_force"].reshape(-1, 3), axis=1)

    out = args.output or os.path.join(args.dir if os.path.isdir(args.dir) else os.path.dirname(args.dir) or ".",
                                      "configuration.png")
    size = 7.0
    fig, ax = plt.subplots(figsize=(size, size * ly / lx + 0.6))
    cell = Rectangle((0, 0), lx, ly, fill=False, lw=1.2, ec="black", zorder=3)
    ax.add_patch(cell)
    shifts = image_shifts(lx, ly, offset)

    # Disks and their images that reach into the cell.
    circles = []
    for (x, y), di in zip(pos, dia):
        r = 0.5 * di
        for sx, sy in shifts:
            cx, cy = x + sx, y + sy
            if -r < cx < lx + r and -r < cy < ly + r:
                circles.append(Circle((cx, cy), r))
    disks = PatchCollection(circles, facecolor="#f2f2f2", edgecolor="0.35", lw=0.8, zorder=1)
    ax.add_collection(disks)
    disks.set_clip_path(cell)  # after add_collection, which sets the axes clip

    # Force bars from x_i to x_i + branch (the partner's nearest image), and
    # the images of those that stick out of the cell.
    fmax = float(force.max()) if force.size else 0.0
    wmax = args.max_width * float(np.mean(dia))
    polys = []
    for (i, _j), b, f in zip(pairs, branch, force):
        if fmax <= 0.0 or f <= 0.0:
            continue
        a = pos[i]
        for sx, sy in shifts:
            shift = np.array([sx, sy])
            p0, p1 = a + shift, a + b + shift
            lo, hi = np.minimum(p0, p1), np.maximum(p0, p1)
            if hi[0] < 0 or lo[0] > lx or hi[1] < 0 or lo[1] > ly:
                continue
            poly = bar_polygon(p0, p1, wmax * f / fmax)
            if poly is not None:
                polys.append(poly)
    bars = PolyCollection(polys, facecolor="black", edgecolor="black", lw=0.2, zorder=2)
    ax.add_collection(bars)
    bars.set_clip_path(cell)

    ax.set_xlim(-0.02 * lx, 1.02 * lx)
    ax.set_ylim(-0.02 * ly, 1.02 * ly)
    ax.set_aspect("equal")
    ax.set_xlabel("x (flow)")
    ax.set_ylabel("y (gradient)")
    ax.set_title(f"snapshot {name}: strain {float(at['strain']):.3f}, N = {len(dia)}, "
                 f"{len(force)} contacts, largest |F| = {fmax:.4g}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=args.dpi)
    print(out)


if __name__ == "__main__":
    main()
