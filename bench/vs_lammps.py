"""Driver of bench/vs_lammps.sh (read that file's header first)."""
import json, math, os, random, re, statistics, subprocess, tempfile

MODE = os.environ.get("MODE", "quick")
PARALLEL = os.environ.get("PARALLEL", "0") == "1"
PARTFLOW, LMP, OUT = os.environ["PARTFLOW"], os.environ["LMP"], os.environ["OUT"]
SIZES = [int(s) for s in (os.environ.get("SIZES") or "1000 8000").split()]
REPS_ENV = os.environ.get("REPS")
TMP = tempfile.mkdtemp(prefix="pf-vs-lammps-")

GROW = 0.5          # strain of the growth from half to full size (both codes)
SAMPLE = 0.01       # strain between stress samples (both codes)
CHUNK = 0.2         # strain per LAMMPS run between manual box flips
# Neighbour skin in d, both codes (SKIN=...). 0.2 is the skin of the LAMMPS
# figures quoted in the issue (#4); docs/performance.md has a skin scan.
SKIN = float(os.environ.get("SKIN") or 0.2)

def windows(n):
    """(S0 = growth + warm-up strain, d1, d2, reps): timed window d2 - d1, averaged window d2."""
    if MODE == "long":
        return (3.0, 0.5, 5.0, int(REPS_ENV or 3))
    if n <= 2000:
        return (1.5, 0.5, 3.0, int(REPS_ENV or 3))
    return (1.5, 0.25, 1.5, int(REPS_ENV or 2))

def partflow_cfg(n):
    return f"""[system]
dimension = 3
particles = {n}
solid_fraction = 0.6
[contact]
model = "linear"
k_star = 1e4
restitution = 0.7
friction = 0.5
tangential_stiffness_ratio = 1.0
friction_limit = "total"
[shear]
rate = 1.0
[run]
initial = "random-grow"
grow_strain = {GROW}
fluctuation = 0.5
[output]
sample_interval = {SAMPLE}
[neighbor]
skin = {SKIN}
"""

def run_partflow(n, strain, s0, threads, tag):
    path = os.path.join(TMP, tag + ".toml")
    seed = int(tag.rsplit("-r", 1)[1].split("-")[0]) + 1  # the repetition number
    open(path, "w").write(partflow_cfg(n).replace(
        "fluctuation = 0.5\n", f"fluctuation = 0.5\nstrain = {strain}\nwarmup_strain = {s0}\nseed = {seed}\n"))
    d = os.path.join(TMP, tag)
    p = subprocess.run(["/usr/bin/time", "-f", "CPUTIME %U %S", PARTFLOW, "run", path, "--out", d, "--force",
                        "--quiet", "--threads", str(threads)], capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"partflow failed ({tag}): {p.stderr}")
    s = json.load(open(os.path.join(d, "summary.json")))
    u, sy = re.findall(r"CPUTIME ([0-9.]+) ([0-9.]+)", p.stderr)[-1]
    s["cpu_time_s"] = float(u) + float(sy)
    return s

def partflow_case(n, threads, tag):
    s0, d1, d2, _ = windows(n)
    a = run_partflow(n, s0 + d1, s0, threads, tag + "-a")
    b = run_partflow(n, s0 + d2, s0, threads, tag + "-b")
    per_step = (b["wall_time_s"] - a["wall_time_s"]) / (b["steps"] - a["steps"])
    if per_step <= 0:  # the longer run was faster: other load on the machine swamped the difference
        print(f"  warning: {tag}: non-positive time difference, repetition unusable", flush=True)
        per_step = float("nan")
    cpu_per_step = (b["cpu_time_s"] - a["cpu_time_s"]) / (b["steps"] - a["steps"])
    st = b["stress"]["inertial"]
    return dict(per_step=per_step, cpu_per_step=cpu_per_step, steps=b["steps"] - a["steps"], derived=b["derived"], box=b["box"],
                coordination=b["coordination_number"]["mean"],
                stress={c: (st[c]["mean"], st[c]["stderr"]) for c in ("xx", "yy", "zz", "xy")})

def random_start(n, L, seed, path):
    """Random sequential insertion of n spheres of diameter 1/2 in a periodic cube of side L (nu/8),
    velocities u = gammadot y x + N(0, 0.5^2) per component (LAMMPS' temp/deform profile)."""
    rng = random.Random(seed)
    dmin = 0.5
    nc = max(1, int(L // dmin))
    cs = L / nc
    cells = {}
    pos = []
    while len(pos) < n:
        p = [rng.random() * L for _ in range(3)]
        c = [int(x // cs) % nc for x in p]
        ok = True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for q in cells.get(((c[0] + dx) % nc, (c[1] + dy) % nc, (c[2] + dz) % nc), ()):
                        r2 = 0.0
                        for a in range(3):
                            x = p[a] - q[a]
                            x -= L * round(x / L)
                            r2 += x * x
                        if r2 < dmin * dmin:
                            ok = False
        if ok:
            pos.append(p)
            cells.setdefault(tuple(c), []).append(p)
    with open(path, "w") as f:
        f.write(f"partflow vs_lammps random start\n\n{n} atoms\n1 atom types\n0 {L!r} xlo xhi\n0 {L!r} ylo yhi\n"
                f"0 {L!r} zlo zhi\n0 0 0 xy xz yz\n\nAtoms # sphere\n\n")
        for i, p in enumerate(pos):
            f.write(f"{i + 1} 1 0.5 1.0 {p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write("\nVelocities\n\n")
        for i, p in enumerate(pos):
            f.write(f"{i + 1} {p[1] + rng.gauss(0, 0.5)!r} {rng.gauss(0, 0.5)!r} {rng.gauss(0, 0.5)!r} 0 0 0\n")

def lammps_input(style, derived, L, s0, d2):
    k = derived["stiffness"]
    m = derived["mass"]
    meff = 0.5 * m
    gamma_n = derived["damping_coefficient"] / meff  # LAMMPS mass_velocity damping: F = -gamma_n m_eff v_n
    dt = derived["dt"]
    chunk = round(CHUNK / dt)
    grow_steps = round(GROW / dt)
    grow_chunks = max(1, math.ceil(grow_steps / chunk))
    warm_chunks = max(1, round((s0 - GROW) / CHUNK))
    meas_chunks = max(1, round(d2 / CHUNK))
    every = max(1, round(SAMPLE / dt))
    if style == "granular":
        pair = (f"pair_style granular\npair_coeff * * hooke {k!r} {gamma_n!r} tangential linear_history {k!r} 0.0 0.5 "
                f"damping mass_velocity")
    else:
        pair = f"pair_style gran/hooke/history {k!r} {k!r} {gamma_n!r} 0.0 0.5 0\npair_coeff * *"
    # One flip-check-and-run block, repeated by a loop.
    block = lambda name, count, extra="": f"""variable {name} loop {count}
label {name}_top
if "$(xy) > $(0.5*lx - 0.5*{CHUNK}*ly)" then "change_box all xy delta $(-lx) units box"
{extra}run {chunk}
next {name}
jump SELF {name}_top
"""
    return f"""# generated by bench/vs_lammps.py: {style}
units lj
atom_style sphere 1
dimension 3
boundary p p p
newton on
comm_modify vel yes
box tilt large
read_data data.lmp
set type 1 mass {m!r}
timestep {dt!r}
neighbor {SKIN} bin
neigh_modify delay 0 every 1 check yes
# growth from d = 1/2 to 1 at constant mass (partflow random-grow), with pair granular and a fixed
# cutoff (the list must cover the final size while radii grow). The pair style comes before
# fix deform: its history fix must precede a fix that migrates atoms.
pair_style granular
pair_coeff * * hooke {k!r} {gamma_n!r} tangential linear_history {k!r} 0.0 0.5 damping mass_velocity cutoff 1.0
fix integrate all nve/sphere
fix shear all deform 1 xy erate 1.0 remap v flip no
compute tdef all temp/deform
compute press all pressure tdef
thermo_style custom step atoms temp c_press[1] c_press[2] c_press[4] xy
thermo_modify temp tdef
thermo {10 * chunk}
variable dia equal 0.5+0.5*step/{grow_chunks * chunk}
fix grow all adapt 1 atom diameter v_dia mass no
{block("g", grow_chunks)}unfix grow
set type 1 diameter 1.0
set type 1 mass {m!r}
unfix shear
{pair}
fix shear all deform 1 xy erate 1.0 remap v flip no
{block("w", warm_chunks)}
fix stress all ave/time {every} 1 {every} c_press[1] c_press[2] c_press[3] c_press[4] file stress.dat
print "MEASURE_BEGIN"
{block("m", meas_chunks)}
print "MEASURE_END"
"""

def run_lammps(style, n, derived, L, ranks, tag):
    s0, d1, d2, _ = windows(n)
    d = os.path.join(TMP, tag)
    os.makedirs(d, exist_ok=True)
    random_start(n, L, 1000 + len(tag) + 7 * int(tag.rsplit("-r", 1)[1]), os.path.join(d, "data.lmp"))
    open(os.path.join(d, "in.lmp"), "w").write(lammps_input(style, derived, L, s0, d2))
    cmd = [LMP, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run(cmd, cwd=d, capture_output=True, text=True, env=env)
    log = open(os.path.join(d, "log.lammps")).read()
    if p.returncode or "MEASURE_END" not in log:
        raise SystemExit(f"LAMMPS failed ({tag}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}\n{log[-3000:]}")
    meas = log[log.index("MEASURE_BEGIN"):log.index("MEASURE_END")]
    loops = [(float(t), int(s)) for t, s in re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", meas)]
    t = sum(x for x, _ in loops)
    steps = sum(s for _, s in loops)
    # CPU time of rank 0: LAMMPS prints "x% CPU use" (CPU time / wall time) after each loop.
    cpu_pct = [float(c) for c in re.findall(r"([0-9.]+)% CPU use", meas)]
    cpu = sum(x * c / 100.0 for (x, _), c in zip(loops, cpu_pct)) if len(cpu_pct) == len(loops) else float("nan")
    rows = [list(map(float, l.split()[1:])) for l in open(os.path.join(d, "stress.dat")) if not l.startswith("#")]
    # LAMMPS pressure tensor P (compression positive); partflow reports xx = P_xx, yy = P_yy, zz = P_zz and
    # xy = -P_xy (shear resistance, positive). Units: rho = d = gammadot = 1, so the inertial scaling is 1.
    comps = {"xx": [r[0] for r in rows], "yy": [r[1] for r in rows], "zz": [r[2] for r in rows],
             "xy": [-r[3] for r in rows]}
    stress = {c: block_mean(v) for c, v in comps.items()}
    builds = re.findall(r"Neighbor list builds = (\d+)", meas)
    return dict(per_step=t / steps, cpu_per_step=cpu / steps, steps=steps, stress=stress,
                steps_per_build=steps / max(1, sum(int(b) for b in builds)))

def block_mean(v, blocks=10):
    """Mean and standard error from `blocks` contiguous block means."""
    nb = len(v) // blocks
    means = [statistics.mean(v[i * nb:(i + 1) * nb]) for i in range(blocks)]
    return statistics.mean(v), statistics.stdev(means) / math.sqrt(blocks)

def mstd(x):
    return (statistics.mean(x), statistics.stdev(x) if len(x) > 1 else float("nan"))

def fmt(ms, f="%.3g"):
    m, s = ms
    return (f % m) + ("" if s != s else " ± " + (f % s))

results = []
for n in SIZES:
    s0, d1, d2, reps = windows(n)
    configs = [("partflow", 1), ("granular", 1), ("gran/hooke/history", 1)]
    if PARALLEL and n == max(SIZES):
        configs += [("partflow", 2), ("granular", 2), ("gran/hooke/history", 2)]
    runs = {c: [] for c in configs}
    derived = box = None
    for r in range(reps):
        order = configs if r % 2 == 0 else list(reversed(configs))
        if derived is None:  # partflow first once: LAMMPS takes its coefficients from summary.json
            order = sorted(order, key=lambda c: c[0] != "partflow")
        for code, par in order:
            tag = f"{n}-{code.replace('/', '_')}-p{par}-r{r}"
            if code == "partflow":
                res = partflow_case(n, par, tag)
                derived, box = res["derived"], res["box"]
            else:
                res = run_lammps(code, n, derived, box[0], par, tag)
            runs[(code, par)].append(res)
            print(f"  N={n} rep {r} {code} x{par}: {1e6 * res['per_step']:.1f} us/step", flush=True)
    results.append(dict(N=n, windows=dict(S0=s0, d1=d1, d2=d2, reps=reps), derived=derived, runs={
        f"{c}|{p}": v for (c, p), v in runs.items()}))

    print(f"\nN = {n}: steady phase after strain {s0}; timed {d2 - d1} (partflow) / {d2} (LAMMPS) "
          f"strain; stresses averaged over {d2} strain; {reps} repetitions (mean ± sd)")
    print("| code | ranks/threads | wall us/step | particle-steps/s (wall) | partflow speed-up (wall) | "
          "CPU us/step | partflow speed-up (CPU) | tau_xy | tau_yy | tau_xx | tau_zz |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (code, par) in configs:
        v = runs[(code, par)]
        ps = [n / x["per_step"] for x in v]
        pf = runs[("partflow", par)]
        # speed-up per repetition (same repetition, adjacent in time), then mean ± sd
        ratio = [b["per_step"] / a["per_step"] for a, b in zip(pf, v)] if code != "partflow" else None
        cratio = [b["cpu_per_step"] / a["cpu_per_step"] for a, b in zip(pf, v)] if code != "partflow" else None
        def st(c):
            return (statistics.mean(x["stress"][c][0] for x in v),
                    math.sqrt(statistics.mean(x["stress"][c][1] ** 2 for x in v) / len(v)))
        cells = [fmt(st(c)) for c in ("xy", "yy", "xx", "zz")]
        print(f"| {code} | {par} | {fmt(mstd([1e6 * x['per_step'] for x in v]), '%.1f')} | "
              f"{fmt(mstd([p / 1e6 for p in ps]), '%.3f')} M | "
              f"{fmt(mstd(ratio), '%.2f') + 'x' if ratio else '-'} | "
              f"{fmt(mstd([1e6 * x['cpu_per_step'] for x in v]), '%.1f')} | "
              f"{fmt(mstd(cratio), '%.2f') + 'x' if cratio else '-'} | " + " | ".join(cells) + " |")
    print("(time ± : sample sd over repetitions; speed-up = LAMMPS time / partflow time of the same repetition; CPU "
          "columns use process CPU time, robust against other load on the machine, meaningful for 1 thread/rank; "
          "stress ± : standard error of the mean, from each run's block standard error, in rho d^2 gammadot^2)")
json.dump(results, open(os.path.join(OUT, "vs_lammps.json"), "w"), indent=1)
subprocess.run(["rm", "-rf", TMP])
