"""Diagnostic of the 2D peer comparison (case babic2d of bench/vs_lammps.py): the same initial state in
partflow and in LAMMPS, longer runs, several seeds, stress parts and structure.

    PARTFLOW=build-bench/partflow LMP=lmp OUT=/tmp/probe SEEDS="1 2 3" STRAIN=20 START=partflow \\
        STYLE=gran/hooke/history /usr/bin/python3 bench/babic2d_probe.py

(/usr/bin/python3: numpy and h5py from Debian.) Per seed:
  START=partflow: partflow's own hexagonal start (run.initial = "hexagonal", seed) is read from its first
    snapshot (snapshots/000000.h5, doubles) and written as LAMMPS' data file, with v_x + gammadot L_y/2
    (partflow's imposed profile is gammadot (y - L_y/2), LAMMPS' temp/deform one gammadot (y - ylo), ylo = 0:
    a Galilean boost, which changes no relative motion).
  START=bench: vs_lammps.py's LAMMPS start before commit "vs_lammps babic2d: LAMMPS starts from partflow's
    state" (old_hexagonal_start: N(0, 0.5^2) per component, mean momentum not removed) is given to partflow
    too, as a CSV (initial = "file", v_x - gammadot L_y/2).
So both codes integrate the same state; each code with the conventions of the LAMMPS style (vs_lammps.py
MATCH). The LAMMPS input is vs_lammps.py's (lammps_input) with the stress fix moved before the first run,
the kinetic tensor of temp/deform logged beside c_press, and a dump every SNAP strain.
Printed: the first samples of tau_xy of both codes (the same state: they agree until chaos separates
them), then per seed and strain window the mean tau_xy, tau_yy, their kinetic parts, and from the
snapshots the mean local bond order <|psi_6|>, the layer order max_n |<exp(2 pi i n y/L_y)>| and the
shear-band indicator (RMS deviation of the binned u_x(y) from the imposed profile over gammadot L_y/2).
"""
import glob, json, math, os, random, re, subprocess, sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.environ["OUT"]
os.makedirs(OUT, exist_ok=True)
os.environ.setdefault("CASES", "babic2d")
sys.path.insert(0, HERE)
import vs_lammps as vl  # noqa: E402  (reads PARTFLOW, LMP, OUT from the environment)

subprocess.run(["rm", "-rf", vl.TMP])
PARTFLOW, LMP = vl.PARTFLOW, vl.LMP
N = int(os.environ.get("N") or 1000)
SEEDS = [int(s) for s in (os.environ.get("SEEDS") or "1 2 3").split()]
STRAIN = float(os.environ.get("STRAIN") or 20.0)
SNAP = float(os.environ.get("SNAP") or 0.5)
START = os.environ.get("START") or "partflow"
STYLE = os.environ.get("STYLE") or "gran/hooke/history"
ARM = {"partflow": "radius", "partflow-cp": "contact_point"}[vl.MATCH[STYLE]]
WINDOWS = [tuple(float(x) for x in w.split("-")) for w in (os.environ.get("WINDOWS") or "2-4.5 5-20").split()]
CASE = "babic2d"


def partflow_run(seed, d, start_csv=None, box=None, strain=STRAIN):
    cfg = vl.partflow_cfg(CASE, N, ARM)
    cfg = cfg.replace("fluctuation = 0.5\n",
                      f"fluctuation = 0.5\nstrain = {strain}\nwarmup_strain = {min(1.0, strain / 2)}\nseed = {seed}\n")
    cfg = cfg.replace("[output]\n", f"[output]\nsnapshot_interval = {SNAP}\n")
    if start_csv:
        cfg = cfg.replace(f"particles = {N}\nsolid_fraction = 0.8\n", f"box = [{box[0]!r}, {box[1]!r}]\n")
        cfg = cfg.replace('initial = "hexagonal"\n', f'initial = "file"\ninitial_file = "{start_csv}"\n')
        cfg = cfg.replace("fluctuation = 0.5\n", "")
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "c.toml"), "w").write(cfg)
    subprocess.run(["nice", "-n", "19", PARTFLOW, "run", "c.toml", "--out", "pf", "--force", "--quiet", "--threads", "1"],
                   cwd=d, check=True)
    return json.load(open(os.path.join(d, "pf", "summary.json")))


def pf_snapshots(d):
    """[(strain, x (n,2), v (n,2), Lx, Ly, offset)] of partflow's snapshots, id order."""
    out = []
    for f in sorted(glob.glob(os.path.join(d, "pf", "snapshots", "*.h5"))):
        with h5py.File(f, "r") as h:
            g = h["snapshot"]
            order = np.argsort(g["id"][:])
            box = g.attrs["box"]
            out.append((float(g.attrs["strain"]), g["position"][:][order, :2], g["velocity"][:][order, :2],
                        float(box[0]), float(box[1]), float(g.attrs["lees_edwards_offset"]), g["angular_velocity"][:][order, 2]))
    return out


def write_lammps_data(path, x, v, w, Lx, Ly, boost, tilt=0.0):
    vl.disk_data(path, Lx, Ly, tilt, [(p[0], p[1], u[0] + boost, u[1], wz) for p, u, wz in zip(x, v, w)],
                 "babic2d_probe start")


def old_hexagonal_start(n, Lx, Ly, seed, path):
    """vs_lammps.py's LAMMPS start before it took partflow's own state: partflow's lattice, velocities
    u = gammadot y x + N(0, 0.5^2) per component (twice partflow's fluctuation energy; mean momentum not
    removed)."""
    rng = random.Random(seed)
    a = math.sqrt(2 * Lx * Ly / (math.sqrt(3) * n))
    nx = round(Lx / a)
    ny = n // nx
    ax, ay = Lx / nx, Ly / ny
    pos = [((i + 0.5 * (j % 2) + 0.25) * ax, (j + 0.5) * ay) for j in range(ny) for i in range(nx)]
    vl.disk_data(path, Lx, Ly, 0.0, [(x, y, y + rng.gauss(0, 0.5), rng.gauss(0, 0.5), 0.0) for x, y in pos],
                 "vs_lammps hexagonal start (before)")


def read_lammps_data(path):
    txt = open(path).read()
    atoms = txt.split("Atoms # sphere")[1].split("Velocities")[0].split("\n")
    vel = txt.split("Velocities")[1].split("\n")
    a = np.array([list(map(float, l.split())) for l in atoms if l.strip()])
    b = np.array([list(map(float, l.split())) for l in vel if l.strip()])
    a, b = a[np.argsort(a[:, 0])], b[np.argsort(b[:, 0])]
    return a[:, 4:6], b[:, 1:3], b[:, 6]


def lammps_run(d, derived):
    every = max(1, round(vl.SAMPLE / derived["dt"]))
    snap = max(1, round(SNAP / derived["dt"]))
    inp = vl.lammps_input(CASE, STYLE, derived, vl.CHUNK, STRAIN - vl.CHUNK, contacts=False)
    fix = re.search(r"^fix stress all ave/time.*$", inp, re.M).group(0)
    inp = inp.replace(fix + "\n", "")
    extra = (f"fix stress all ave/time {every} 1 {every} c_press[1] c_press[2] c_press[3] c_press[4] "
             f"c_tdef[1] c_tdef[2] c_tdef[4] file stress.dat format \" %.15g\"\n"
             f"dump snap all custom {snap} dump.lmp id x y vx vy omegaz\n"
             f"dump_modify snap sort id format float %.17g\n")
    inp = inp.replace("thermo 100000\n", "thermo 100000\n" + extra, 1)
    open(os.path.join(d, "in.lmp"), "w").write(inp)
    subprocess.run(["nice", "-n", "19", LMP, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"],
                   cwd=d, check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))


def lammps_series(d, area):
    rows = np.array([list(map(float, l.split())) for l in open(os.path.join(d, "stress.dat")) if not l.startswith("#")])
    steps = rows[:, 0].astype(np.int64)
    return steps, {"xy": -rows[:, 4], "yy": rows[:, 2], "xx": rows[:, 1],
                   "kin_xy": -rows[:, 7] / area, "kin_yy": rows[:, 6] / area}


def pf_series(d):
    with h5py.File(os.path.join(d, "pf", "timeseries.h5"), "r") as h:
        t = h["timeseries"]
        steps = t["step"][:].astype(np.int64)
        return steps, {"xy": t["stress.inertial.xy"][:], "yy": t["stress.inertial.yy"][:],
                       "xx": t["stress.inertial.xx"][:], "kin_xy": t["stress_kinetic.inertial.xy"][:],
                       "kin_yy": t["stress_kinetic.inertial.yy"][:]}


def lammps_snapshots(d):
    out = []
    lines = open(os.path.join(d, "dump.lmp")).read().split("ITEM: TIMESTEP\n")[1:]
    for fr in lines:
        L = fr.split("\n")
        step = int(L[0])
        n = int(L[2])
        xlo_b, xhi_b, xy = map(float, L[4].split())
        ylo, yhi = map(float, L[5].split()[:2])
        xlo, xhi = xlo_b - min(0.0, xy), xhi_b - max(0.0, xy)
        a = np.array([list(map(float, l.split())) for l in L[8:8 + n]])
        out.append((step, a[:, 1:3], a[:, 3:5], xhi - xlo, yhi - ylo, xy, a[:, 5]))
    return out


def structure(x, v, Lx, Ly, off, ref_y0):
    """(<|psi_6|>, layer order, shear-band indicator) of one frame; ref_y0: y of zero imposed velocity."""
    r = x[None, :, :] - x[:, None, :]
    ny = np.round(r[..., 1] / Ly)
    rx = r[..., 0] - ny * off
    ry = r[..., 1] - ny * Ly
    rx -= Lx * np.round(rx / Lx)
    d2 = rx * rx + ry * ry
    nb = (d2 < 1.35 ** 2) & (d2 > 0)
    z = np.exp(6j * np.arctan2(ry, rx)) * nb
    cnt = nb.sum(1)
    psi = np.abs(z.sum(1) / np.maximum(cnt, 1))
    ks = np.arange(2, 2 * int(math.sqrt(len(x))) + 20)
    layer = np.abs(np.exp(2j * math.pi * np.outer(ks, x[:, 1]) / Ly).mean(1)).max()
    bins = max(4, int(Ly // 1.0))
    b = np.minimum(bins - 1, ((x[:, 1] % Ly) / Ly * bins).astype(int))
    dev = []
    for k in range(bins):
        m = b == k
        if m.any():
            y = (k + 0.5) * Ly / bins
            dev.append(v[m, 0].mean() - (y - ref_y0))
    band = math.sqrt(np.mean(np.square(dev))) / (0.5 * Ly)
    return psi.mean(), layer, band


def window_mean(strain, y, lo, hi):
    m = (strain >= lo) & (strain <= hi)
    v = y[m]
    nb = 10
    k = len(v) // nb
    means = [v[i * k:(i + 1) * k].mean() for i in range(nb)]
    return v.mean(), np.std(means, ddof=1) / math.sqrt(nb)


def main():
    print(f"babic2d probe: N = {N}, strain {STRAIN}, START = {START}, LAMMPS {STYLE} vs partflow arm {ARM}, seeds {SEEDS}")
    table = []
    for seed in SEEDS:
        d = os.path.join(OUT, f"s{seed}")
        lmpd = os.path.join(d, "lmp")
        os.makedirs(lmpd, exist_ok=True)
        if START == "partflow":
            s = partflow_run(seed, d)
            snaps = pf_snapshots(d)
            _, x0, v0, Lx, Ly, _, w0 = snaps[0]
            # LEAD=1: start LAMMPS with the tilt gammadot L_y dt. fix deform sets the tilt at the end of a step,
            # so the forces of step n see the tilt of step n - 1 (a constant lag of gammadot L_y dt in the
            # image offset); partflow advances the offset before the forces. With the lead the two codes use
            # the same offset at every step.
            lead = (Ly * s["derived"]["dt"] if os.environ.get("LEAD") == "1" else 0.0)
            write_lammps_data(os.path.join(lmpd, "data.lmp"), x0, v0, w0, Lx, Ly, 0.5 * Ly, lead)
        else:
            # the box of partflow's hexagonal start (one short run), then vs_lammps.py's LAMMPS start
            s0 = partflow_run(seed, os.path.join(d, "box"), strain=0.05)
            Lx, Ly = s0["box"][0], s0["box"][1]
            old_hexagonal_start(N, Lx, Ly, 1000 + seed, os.path.join(lmpd, "data.lmp"))
            x0, v0, w0 = read_lammps_data(os.path.join(lmpd, "data.lmp"))
            with open(os.path.join(d, "start.csv"), "w") as f:
                f.write("x,y,vx,vy,wz,diameter\n")
                for p, u, w in zip(x0, v0, w0):
                    f.write(f"{p[0]!r},{p[1]!r},{u[0] - 0.5 * Ly!r},{u[1]!r},{w!r},1.0\n")
            s = partflow_run(seed, d, "start.csv", (Lx, Ly))
            snaps = pf_snapshots(d)
        derived = s["derived"]
        lammps_run(lmpd, derived)
        area = Lx * Ly
        dt = derived["dt"]
        ps, pser = pf_series(d)
        ls, lser = lammps_series(lmpd, area)
        # the same state: compare sample by sample while the trajectories are still the same
        pi = {int(st): k for k, st in enumerate(ps)}
        li = {int(st): k for k, st in enumerate(ls)}
        both = sorted(set(pi) & set(li))
        common = sorted(set(min(both, key=lambda st: abs(st * dt - g)) for g in
                            (0, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0)))
        # (tau_yy: partflow's tau_xy is the symmetrised -(Pi_xy + Pi_yx)/2, LAMMPS' -P_xy = -sum dx F_y / A,
        # equal on average, not sample by sample while the spins spin up)
        print(f"\nseed {seed}: first samples, tau_yy and kinetic tau_yy, partflow / LAMMPS (same initial state)")
        for st in common:
            a, b = pser["yy"][pi[st]], lser["yy"][li[st]]
            ka, kb = pser["kin_yy"][pi[st]], lser["kin_yy"][li[st]]
            print(f"  strain {st * dt:.3f}: {a:.10g} / {b:.10g} (rel {abs(a - b) / abs(b):.1e}); "
                  f"kinetic {ka:.10g} / {kb:.10g} (rel {abs(ka - kb) / abs(kb):.1e})")
        lsnaps = lammps_snapshots(lmpd)
        for code, strain, ser, frames, y0 in (
                ("partflow", ps * dt, pser, [(f[0], f[1], f[2], f[3], f[4], f[5]) for f in snaps], 0.5 * Ly),
                ("lammps", ls * dt, lser, [(f[0] * dt, f[1], f[2], f[3], f[4], f[5]) for f in lsnaps], 0.0)):
            bins = np.arange(0.0, STRAIN + 1e-9, 1.0)
            prof = [ser["xy"][(strain >= a) & (strain < b)].mean() for a, b in zip(bins[:-1], bins[1:])]
            print(f"  {code}: tau_xy per unit strain from 0: " + " ".join(f"{x:.1f}" for x in prof))
            st = [(g, *structure(x, v, a, b, o, y0)) for g, x, v, a, b, o in frames]
            st = np.array(st)
            for lo, hi in WINDOWS:
                row = dict(seed=seed, code=code, window=f"{lo:g}-{hi:g}")
                for q in ("xy", "yy", "kin_xy", "kin_yy"):
                    row[q] = window_mean(strain, ser[q], lo, hi)
                m = (st[:, 0] >= lo) & (st[:, 0] <= hi)
                row["psi6"], row["layer"], row["band"] = (st[m, k].mean() for k in (1, 2, 3))
                table.append(row)
            np.savetxt(os.path.join(d, f"structure_{code}.txt"), st, header="strain psi6 layer band")
    print("\n| seed | code | strain window | tau_xy | tau_yy | kinetic xy | kinetic yy | <abs psi6> | layer order | band |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        f = lambda q: f"{r[q][0]:.2f} +- {r[q][1]:.2f}"
        print(f"| {r['seed']} | {r['code']} | {r['window']} | {f('xy')} | {f('yy')} | {f('kin_xy')} | {f('kin_yy')} | "
              f"{r['psi6']:.3f} | {r['layer']:.3f} | {r['band']:.3f} |")
    for w in sorted(set(r["window"] for r in table)):
        for code in ("partflow", "lammps"):
            rs = [r for r in table if r["window"] == w and r["code"] == code]
            xy = [r["xy"][0] for r in rs]
            yy = [r["yy"][0] for r in rs]
            sd = lambda a: np.std(a, ddof=1) / math.sqrt(len(a)) if len(a) > 1 else float("nan")
            print(f"window {w}, {code}: mean over {len(rs)} seeds tau_xy {np.mean(xy):.2f} +- {sd(xy):.2f}, "
                  f"tau_yy {np.mean(yy):.2f} +- {sd(yy):.2f} (+-: seed scatter / sqrt(seeds))")
    json.dump(table, open(os.path.join(OUT, "probe.json"), "w"), indent=1, default=lambda o: list(o) if isinstance(o, tuple) else float(o))


if __name__ == "__main__":
    main()
