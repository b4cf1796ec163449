#!/usr/bin/env python3
"""Snapshot outputs read back the way their tools read them (docs/outputs.md).

    snapshot_outputs_test.py PARTFLOW_BINARY PLOT_SCRIPT [--keep]

Runs `partflow run --set output.snapshot_interval=1 --set run.strain=3
--set run.warmup_strain=1` into a temporary directory, then checks
  * snapshots.h5 with h5py: datasets, shapes and values, attributes;
  * snapshots.xmf: every DataItem "file.h5:/path" resolves (relative to the
    .xmf, as ParaView resolves it) to a dataset of the declared dimensions;
  * snapshots.dump: parsed column by column as OVITO / LAMMPS read it;
  * scripts/plot_configuration.py writes a PNG;
  * a restart from snapshots.h5 starts from the last snapshot exactly;
  * a run killed while writing snapshots leaves every listed snapshot readable.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)


def run_partflow(binary, out, *sets):
    cmd = [binary, "run", "-q", "--out", out]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"partflow run failed ({r.returncode}): {' '.join(cmd)}")
    return r


def check_hdf5(d):
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    with h5py.File(os.path.join(d, "snapshots.h5"), "r") as f:
        names = sorted(f["snapshots"].keys())
        check(int(f.attrs["snapshots"]) == len(names), "index attribute 'snapshots' counts the links")
        check(int(f.attrs["dimension"]) == 2, "index dimension = 2")
        # step 0 and every unit of strain up to 3 (the end may add one more).
        check(len(names) >= 4, f"at least 4 snapshots for strain 3 at interval 1, got {len(names)}")
        check(names == [f"{k:06d}" for k in range(len(names))], "snapshot names are 000000, 000001, ...")
        steps, strains = [], []
        for name in names:
            g = f["snapshots"][name]
            a = g.attrs
            n = int(a["particles"])
            m = int(a["contacts"])
            check(n == summary["particles"], f"{name}: particles = summary particles")
            for key, shape in [("id", (n,)), ("position", (n, 3)), ("velocity", (n, 3)),
                               ("angular_velocity", (n, 3)), ("diameter", (n,)), ("contact_pairs", (m, 2)),
                               ("contact_force", (m, 3)), ("contact_normal_force", (m,)),
                               ("contact_branch", (m, 3)), ("contact_points", (2 * m, 3)),
                               ("contact_segments", (m, 2))]:
                check(key in g and g[key].shape == shape, f"{name}/{key} has shape {shape}")
            for key in ["time", "strain", "step", "box", "lees_edwards_offset", "dimension", "shear_rate"]:
                check(key in a, f"{name}: attribute {key}")
            lx, ly = a["box"]
            check(np.allclose(a["box"], summary["box"]), f"{name}: box = summary box")
            check(0.0 <= a["lees_edwards_offset"] < lx, f"{name}: offset in [0, L_x)")
            # Lees-Edwards offset = gammadot L_y t mod L_x
            check(abs((a["shear_rate"] * ly * a["time"]) % lx - a["lees_edwards_offset"]) < 1e-6 * lx
                  or abs(abs((a["shear_rate"] * ly * a["time"]) % lx - a["lees_edwards_offset"]) - lx) < 1e-6 * lx,
                  f"{name}: offset = gammadot L_y t mod L_x")
            pos, spin = g["position"][()], g["angular_velocity"][()]
            check(np.all(pos[:, 2] == 0.0), f"{name}: z = 0 in 2D")
            check(np.all(g["velocity"][:, 2] == 0.0), f"{name}: v_z = 0 in 2D")
            check(np.all(spin[:, :2] == 0.0), f"{name}: 2D spin is (0, 0, w_z)")
            check(np.all((pos[:, 0] >= 0) & (pos[:, 0] < lx) & (pos[:, 1] >= 0) & (pos[:, 1] < ly)),
                  f"{name}: positions in the cell")
            check(np.all(g["diameter"][()] > 0), f"{name}: diameters > 0")
            check(np.array_equal(g["id"][()], np.arange(n)), f"{name}: id = 0..N-1")
            if m:
                pairs, br = g["contact_pairs"][()], g["contact_branch"][()]
                fo, fn = g["contact_force"][()], g["contact_normal_force"][()]
                pts, seg = g["contact_points"][()], g["contact_segments"][()]
                dia = g["diameter"][()]
                check(np.all((pairs >= 0) & (pairs < n)) and np.all(pairs[:, 0] != pairs[:, 1]),
                      f"{name}: contact pairs index distinct particles")
                dist = np.linalg.norm(br, axis=1)
                check(np.all(dist < 0.5 * (dia[pairs[:, 0]] + dia[pairs[:, 1]])), f"{name}: contacts touch")
                check(np.allclose(fn, np.sum(fo * br, axis=1) / dist), f"{name}: normal force = F . n")
                check(np.allclose(pts[0::2], pos[pairs[:, 0]]), f"{name}: segment starts at x_first")
                check(np.allclose(pts[1::2] - pts[0::2], br), f"{name}: segment = branch vector")
                check(np.array_equal(seg, np.arange(2 * m).reshape(m, 2)), f"{name}: segments (2k, 2k+1)")
                check(np.all(dist < 0.5 * min(lx, ly)), f"{name}: segments do not span the cell")
            steps.append(int(a["step"]))
            strains.append(float(a["strain"]))
        check(steps[0] == 0 and all(b > a for a, b in zip(steps, steps[1:])), "steps start at 0 and increase")
        check(steps[-1] == summary["steps"], "the last snapshot is at the last step")
        check(abs(strains[-1] - summary["derived"]["total_strain"]) < 1e-9, "last strain = total strain")
    return names


def check_xdmf(d, names):
    xmf = os.path.join(d, "snapshots.xmf")
    root = ET.parse(xmf).getroot()
    check(root.tag == "Xdmf", "root element Xdmf")
    series = root.find("Domain/Grid")
    check(series is not None and series.get("CollectionType") == "Temporal", "a temporal collection")
    steps = series.findall("Grid")
    check([s.get("Name") for s in steps] == names, "one XDMF grid per snapshot, same names")
    times = [float(s.find("Time").get("Value")) for s in steps]
    check(all(b > a for a, b in zip(times, times[1:])), "XDMF times increase")
    items = 0
    files = {}
    for step in steps:
        grids = {g.get("Name"): g for g in step.findall("Grid")}
        check("particles" in grids, f"{step.get('Name')}: particles grid")
        check(grids["particles"].find("Topology").get("TopologyType") == "Polyvertex", "particles are Polyvertex")
        if "contacts" in grids:
            check(grids["contacts"].find("Topology").get("TopologyType") == "Polyline", "contacts are Polyline")
        for grid in grids.values():
            topo = grid.find("Topology")
            nelem = int(topo.get("NumberOfElements"))
            for item in grid.iter("DataItem"):
                items += 1
                check(item.get("Format") == "HDF", "DataItems are HDF")
                fname, _, path = item.text.strip().partition(":")
                full = os.path.join(os.path.dirname(xmf), fname)
                dims = tuple(int(x) for x in item.get("Dimensions").split())
                if full not in files:
                    files[full] = h5py.File(full, "r")
                h = files[full]
                ok = path in h and isinstance(h[path], h5py.Dataset)
                check(ok, f"{item.text.strip()} exists")
                if ok:
                    check(h[path].shape == dims, f"{item.text.strip()}: shape {h[path].shape} = declared {dims}")
                    prec = int(item.get("Precision"))
                    check(h[path].dtype.itemsize == prec, f"{item.text.strip()}: precision {prec}")
                    check((item.get("NumberType") == "Int") == (h[path].dtype.kind == "i"), "NumberType matches")
            topo_item = topo.find("DataItem")
            check(int(topo_item.get("Dimensions").split()[0]) == nelem, "topology NumberOfElements = rows")
            geo = grid.find("Geometry/DataItem")
            npoints = int(geo.get("Dimensions").split()[0])
            fname, _, path = topo_item.text.strip().partition(":")
            conn = files[os.path.join(d, fname)][path][()]
            check(conn.min() >= 0 and conn.max() < npoints, "connectivity indexes the geometry")
    for h in files.values():
        h.close()
    check(items > 0, "XDMF has DataItems")


def parse_dump(path):
    """Frames of a LAMMPS text dump, read item by item as OVITO does."""
    frames = []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        check(lines[i] == "ITEM: TIMESTEP", f"dump line {i + 1}: ITEM: TIMESTEP")
        step = int(lines[i + 1])
        check(lines[i + 2] == "ITEM: NUMBER OF ATOMS", "ITEM: NUMBER OF ATOMS")
        n = int(lines[i + 3])
        bounds = lines[i + 4].split()
        check(bounds[:6] == ["ITEM:", "BOX", "BOUNDS", "xy", "xz", "yz"], "triclinic BOX BOUNDS")
        flags = bounds[6:]
        b = [[float(x) for x in lines[i + 5 + k].split()] for k in range(3)]
        check(all(len(r) == 3 for r in b), "three bounds lines of lo hi tilt")
        cols = lines[i + 8].split()
        check(cols[:2] == ["ITEM:", "ATOMS"], "ITEM: ATOMS")
        cols = cols[2:]
        rows = [lines[i + 9 + k].split() for k in range(n)]
        check(all(len(r) == len(cols) for r in rows), "every atom row has every column")
        data = np.array(rows, dtype=float).reshape(n, len(cols))
        frames.append({"step": step, "n": n, "flags": flags, "bounds": b, "cols": cols, "data": data})
        i += 9 + n
    return frames


def check_dump(d, names):
    frames = parse_dump(os.path.join(d, "snapshots.dump"))
    check(len(frames) == len(names), f"one dump frame per snapshot ({len(frames)} vs {len(names)})")
    want = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius"]
    with h5py.File(os.path.join(d, "snapshots.h5"), "r") as f:
        for fr, name in zip(frames, names):
            g = f["snapshots"][name]
            n = int(g.attrs["particles"])
            lx, ly = g.attrs["box"]
            check(fr["cols"] == want, f"dump columns {fr['cols']}")
            check(fr["n"] == n and fr["data"].shape == (n, len(want)), "dump atom count")
            check(fr["step"] == int(g.attrs["step"]), "dump TIMESTEP = snapshot step")
            check(fr["flags"] == ["pp", "pp", "ff"], "2D dump: periodic x, y; free z")
            (xlo_b, xhi_b, xy), (ylo, yhi, xz), (zlo, zhi, yz) = fr["bounds"]
            xlo, xhi = xlo_b - min(0.0, xy), xhi_b - max(0.0, xy)
            check(abs(xlo) < 1e-9 and abs(xhi - lx) < 1e-9 * lx and abs(ylo) < 1e-12 and abs(yhi - ly) < 1e-9 * ly,
                  "dump cell = [0, L_x) x [0, L_y)")
            check(xz == 0.0 and yz == 0.0 and -0.5 * lx <= xy < 0.5 * lx, "tilt xy in [-L_x/2, L_x/2)")
            off = g.attrs["lees_edwards_offset"]
            check(min(abs(xy - off), abs(xy + lx - off)) < 1e-9 * lx, "tilt xy = Lees-Edwards offset mod L_x")
            c = {k: fr["data"][:, j] for j, k in enumerate(want)}
            check(np.array_equal(c["id"], np.arange(1, n + 1)) and np.all(c["type"] == 1), "ids 1..N, type 1")
            x, y, z = c["x"], c["y"], c["z"]
            tol = 1e-9 * lx
            check(np.all((x >= xlo_b - tol) & (x <= xhi_b + tol) & (y >= ylo) & (y <= yhi) & (z >= zlo) & (z <= zhi)),
                  "dump positions inside the box bounds")
            s = x - xy * y / ly
            check(np.all((s >= -tol) & (s < lx + tol)), "dump positions inside the triclinic cell")
            pos = g["position"][()]
            dx = (x - pos[:, 0]) / lx
            check(np.allclose(dx, np.round(dx), atol=1e-9) and np.allclose(y, pos[:, 1], rtol=1e-10, atol=1e-10),
                  "dump x = HDF5 x + k L_x, y = HDF5 y")
            v, w = g["velocity"][()], g["angular_velocity"][()]
            for k, col in enumerate(["vx", "vy", "vz"]):
                check(np.allclose(c[col], v[:, k], rtol=1e-10, atol=1e-10), f"dump {col} = HDF5 velocity")
            for k, col in enumerate(["omegax", "omegay", "omegaz"]):
                check(np.allclose(c[col], w[:, k], rtol=1e-10, atol=1e-10), f"dump {col} = HDF5 angular_velocity")
            check(np.allclose(c["radius"], 0.5 * g["diameter"][()], rtol=1e-10), "dump radius = diameter / 2")


def check_png(d, script):
    out = os.path.join(d, "picture.png")
    for extra in ([], ["--snapshot", "1"]):
        if os.path.exists(out):
            os.remove(out)
        r = subprocess.run([sys.executable, script, d, "-o", out] + extra, capture_output=True, text=True)
        check(r.returncode == 0, f"plot_configuration.py {' '.join(extra)} exits 0: {r.stderr}")
        check(os.path.exists(out), "PNG written")
        if os.path.exists(out):
            with open(out, "rb") as f:
                check(f.read(8) == b"\x89PNG\r\n\x1a\n", "PNG signature")
            import matplotlib.image
            img = matplotlib.image.imread(out)
            check(img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 300, f"PNG size {img.shape}")
            # Not blank: the disks and bars make dark pixels.
            check(float((img[:, :, :3].mean(axis=2) < 0.2).mean()) > 0.01, "PNG shows the bars")
    r = subprocess.run([sys.executable, script, d, "--snapshot", "99", "-o", out], capture_output=True, text=True)
    check(r.returncode != 0 and "holds" in r.stderr, "an out-of-range --snapshot is refused with a message")


def check_restart(binary, d, work):
    """A run started from snapshots.h5 begins exactly at its last snapshot."""
    out = os.path.join(work, "restart")
    run_partflow(binary, out, "run.initial=\"file\"", f"run.initial_file=\"{os.path.join(d, 'snapshots.h5')}\"",
                 "run.strain=0.5", "run.warmup_strain=0.1", "output.snapshot_interval=0.25")
    with h5py.File(os.path.join(d, "snapshots.h5"), "r") as f, \
            h5py.File(os.path.join(out, "snapshots.h5"), "r") as g:
        last = f["snapshots"][sorted(f["snapshots"].keys())[-1]]
        first = g["snapshots/000000"]
        for key in ["position", "velocity", "angular_velocity", "diameter"]:
            check(np.array_equal(last[key][()], first[key][()]), f"restart: {key} identical")
        check(np.array_equal(last.attrs["box"], first.attrs["box"]), "restart: box identical")
        check(last.attrs["lees_edwards_offset"] == first.attrs["lees_edwards_offset"], "restart: offset identical")


def check_kill(binary, work):
    """Kill a run while it writes snapshots: what the index lists stays readable."""
    out = os.path.join(work, "killed")
    cmd = [binary, "run", "-q", "--out", out, "--set", "run.strain=400", "--set", "output.snapshot_interval=0.01"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 20
    while time.time() < deadline and not os.path.exists(os.path.join(out, "snapshots", "000050.h5")):
        time.sleep(0.02)
    time.sleep(0.3)
    p.send_signal(signal.SIGKILL)
    p.wait()
    check(not os.path.exists(os.path.join(out, "summary.json")), "the killed run did not finish")
    with h5py.File(os.path.join(out, "snapshots.h5"), "r") as f:
        names = sorted(f["snapshots"].keys())
        check(len(names) > 50, f"snapshots written before the kill ({len(names)})")
        for name in names:
            g = f["snapshots"][name]
            check(g["position"].shape == (int(g.attrs["particles"]), 3), f"killed run: {name} readable")
    root = ET.parse(os.path.join(out, "snapshots.xmf")).getroot()
    xmf_names = [s.get("Name") for s in root.find("Domain/Grid").findall("Grid")]
    check(len(xmf_names) >= len(names) - 1 and xmf_names == names[:len(xmf_names)],
          "killed run: the XDMF lists complete snapshots only")
    for item in root.iter("DataItem"):
        check(os.path.exists(os.path.join(out, item.text.strip().partition(":")[0])), "killed run: XDMF files exist")


def check_run_outputs(d):
    """timeseries.h5 with h5py, summary.csv with the csv module, against summary.json."""
    import csv
    import json

    import numpy as np
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    check(s["complete"] is True, "summary.json: complete")
    with h5py.File(os.path.join(d, "timeseries.h5"), "r") as f:
        ts = f["timeseries"]
        n = ts["step"].shape[0]
        check(n > 10, "timeseries.h5: samples")
        first = int(f.attrs["first_averaged_sample"])
        for name in ["stress.inertial.xy", "stress.inertial.yy", "coordination_number", "dissipation.total"]:
            x = ts[name][()]
            check(x.shape == (n,), f"timeseries.h5: {name} shape")
            check(np.isfinite(x).all(), f"timeseries.h5: {name} finite")
            cum = f["cumulative"][name][()]
            check(abs(cum[-1] - x.mean()) <= 1e-9 * max(1.0, abs(x.mean())), f"cumulative/{name} ends at the mean (eq 16)")
        # The summary's mean is the mean of the samples after the warm-up.
        txy = ts["stress.inertial.xy"][()][first:]
        m = s["stress"]["inertial"]["xy"]["mean"]
        check(abs(txy.mean() - m) <= 1e-9 * abs(m), "summary mean = time-series mean after warm-up")
        spec = f["spectrum/stress_xy"]
        check(spec["angular_frequency"].shape == spec["periodogram"].shape == spec["smoothed"].shape,
              "spectrum datasets share a grid")
    with open(os.path.join(d, "summary.csv")) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 1, "summary.csv: one row")
    row = rows[0]
    for key in ["stress.inertial.xy", "stress.inertial.xy.stderr", "coordination_number", "energy_balance_residual"]:
        check(key in row and row[key] != "", f"summary.csv: column {key}")
    check(abs(float(row["stress.inertial.xy"]) - m) <= 1e-6 * abs(m), "summary.csv agrees with summary.json")


def main():
    binary, script = sys.argv[1], sys.argv[2]
    keep = "--keep" in sys.argv
    work = tempfile.mkdtemp(prefix="partflow_snapshot_test_")
    d = os.path.join(work, "run")
    try:
        run_partflow(binary, d, "output.snapshot_interval=1", "run.strain=3", "run.warmup_strain=1")
        check_run_outputs(d)
        names = check_hdf5(d)
        check_xdmf(d, names)
        check_dump(d, names)
        check_png(d, script)
        check_restart(binary, d, work)
        check_kill(binary, work)
    finally:
        if keep:
            print("kept", work)
        else:
            shutil.rmtree(work, ignore_errors=True)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all snapshot output checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
