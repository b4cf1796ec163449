"""Driver of bench/vs_lammps.sh (read that file's header first).

Cases (CASES, space-separated; default "linear"):
  linear   3D nu = 0.6, linear spring k* = 1e4 + tangential history, e = 0.7, mu = 0.5, K_s = K_n
  hertz    the same with partflow model = "hertz" (F = f k delta, f = sqrt(delta/d); tangential spring and
           both dashpots times f)
  babic2d  2D disks, Babic (1990) C = 0.8, B = 0.01, e = 0.8, mu = 0.5, K_s/K_n = 0.8, hexagonal start
           (LAMMPS starts from partflow's own initial state of the same repetition)
Codes per case: partflow with the two LAMMPS conventions (ARMS, default "radius contact_point": torque arm
R as gran/* styles, R - delta/2 as pair granular; friction cap mu |F_n| = friction_limit "total_absolute"
in both, LAMMPS' cap), LAMMPS gran/hooke/history (gran/hertz/history for hertz) and pair granular.
Each LAMMPS style is compared with the partflow variant of its own conventions
(bench/lammps_contact_check.py checks the mappings on binary collisions).
"""
import json, math, os, random, re, statistics, subprocess, tempfile

MODE = os.environ.get("MODE", "quick")
PARALLEL = os.environ.get("PARALLEL", "0") == "1"
PARTFLOW, LMP, OUT = os.environ["PARTFLOW"], os.environ["LMP"], os.environ["OUT"]
CASES = (os.environ.get("CASES") or "linear").split()
SIZES = [int(s) for s in (os.environ.get("SIZES") or ("1000 8000 27000" if MODE == "long" else "1000 8000")).split()]
SIZES_2D = [int(s) for s in (os.environ.get("SIZES_2D") or "30 1000").split()]
# 2-rank/2-thread runs: PAR_SIZES (sizes, or "all"); default the largest 3D size, all 3D sizes in long mode,
# N = 1000 in 2D (LAMMPS on 2 ranks for 30 disks is no measurement of anything).
PAR_SIZES = os.environ.get("PAR_SIZES") or ("all" if MODE == "long" else "")
ARMS = (os.environ.get("ARMS") or "radius contact_point").split()
REPS_ENV = os.environ.get("REPS")
# Windows override for miniature checks: "S0 d1 d2" (strains) applied to every case and size.
WINDOWS_ENV = os.environ.get("WINDOWS")
TMP = tempfile.mkdtemp(prefix="pf-vs-lammps-")
TIME = "/usr/bin/time"

GROW = float(os.environ.get("GROW") or 0.5)  # strain of the growth from half to full size (3D, both codes)
SAMPLE = 0.01       # strain between stress samples (both codes)
CHUNK = 0.2         # strain per LAMMPS run between manual box flips
# Neighbour skin in d, both codes (SKIN=...). 0.2 is the skin of the LAMMPS
# figures quoted in the issue (#4); docs/performance.md has a skin scan.
SKIN = float(os.environ.get("SKIN") or 0.2)
MU = 0.5
DIAMETER = 1.0

PF_CODE = {"radius": "partflow", "contact_point": "partflow-cp"}
PF_LABEL = {"partflow": "partflow (arm R)", "partflow-cp": "partflow (arm R - delta/2)"}
# partflow variant with the LAMMPS style's own conventions (torque arm; all cap with mu |F_n|).
MATCH = {"gran/hooke/history": "partflow", "gran/hertz/history": "partflow", "granular": "partflow-cp"}


def lammps_styles(case):
    return ["granular", "gran/hertz/history" if case == "hertz" else "gran/hooke/history"]


def dim(case):
    return 2 if case == "babic2d" else 3


def windows(case, n):
    """(S0 = growth + warm-up strain, d1, d2, reps): timed window d2 - d1, averaged window d2."""
    if WINDOWS_ENV:
        s0, d1, d2 = (float(x) for x in WINDOWS_ENV.split())
        return (s0, d1, d2, int(REPS_ENV or 2))
    if dim(case) == 2:  # 2245 steps per strain at B = 0.01
        if n <= 100:
            return (10.0, 10.0, 110.0, int(REPS_ENV or 5)) if MODE == "long" else (10.0, 5.0, 45.0, int(REPS_ENV or 3))
        # From the hexagonal lattice the stress of N = 1000 dips at strain 1-2 and is still rising at 2-4.5
        # (tau_xy 21-22.5 there, 23.5-24 from strain 5 on, both codes; bench/babic2d_probe.py), and one run
        # of 2.5 strain scatters by ~1.2 (sd over seeds): S0 = 5 and an average over 10 strain (long: 30).
        return (5.0, 1.0, 30.0, int(REPS_ENV or 5)) if MODE == "long" else (5.0, 1.0, 10.0, int(REPS_ENV or 3))
    if MODE == "long":
        return (3.0, 0.5, 5.0, int(REPS_ENV or 3))
    if n <= 2000:
        return (1.5, 0.5, 3.0, int(REPS_ENV or 3))
    return (1.5, 0.25, 1.5, int(REPS_ENV or 2))


def partflow_cfg(case, n, arm):
    common = f"""friction = {MU}
friction_limit = "total_absolute"
torque_arm = "{arm}"
[shear]
rate = 1.0
[output]
sample_interval = {SAMPLE}
[neighbor]
skin = {SKIN}
"""
    if dim(case) == 2:
        return f"""[system]
dimension = 2
particles = {n}
solid_fraction = 0.8
[contact]
model = "linear"
B = 0.01
restitution = 0.8
tangential_stiffness_ratio = 0.8
{common}[run]
initial = "hexagonal"
fluctuation = 0.5
"""
    return f"""[system]
dimension = 3
particles = {n}
solid_fraction = 0.6
[contact]
model = "{'hertz' if case == 'hertz' else 'linear'}"
k_star = 1e4
restitution = 0.7
tangential_stiffness_ratio = 1.0
{common}[run]
initial = "random-grow"
grow_strain = {GROW}
fluctuation = 0.5
"""


def rep_of(tag):
    return int(tag.rsplit("-r", 1)[1].split("-")[0])


def run_partflow(case, n, arm, strain, s0, threads, tag):
    path = os.path.join(TMP, tag + ".toml")
    seed = rep_of(tag) + 1
    cfg = partflow_cfg(case, n, arm).replace(
        "fluctuation = 0.5\n", f"fluctuation = 0.5\nstrain = {strain}\nwarmup_strain = {s0}\nseed = {seed}\n")
    open(path, "w").write(cfg)
    d = os.path.join(TMP, tag)
    p = subprocess.run([TIME, "-f", "CPUTIME %U %S %M", PARTFLOW, "run", path, "--out", d, "--force",
                        "--quiet", "--threads", str(threads)], capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"partflow failed ({tag}): {p.stderr}")
    s = json.load(open(os.path.join(d, "summary.json")))
    u, sy, rss = re.findall(r"CPUTIME ([0-9.]+) ([0-9.]+) ([0-9]+)", p.stderr)[-1]
    s["cpu_time_s"] = float(u) + float(sy)
    s["max_rss_bytes"] = int(rss) * 1024
    subprocess.run(["rm", "-rf", d, path])
    return s


def partflow_case(case, n, arm, threads, tag):
    s0, d1, d2, _ = windows(case, n)
    a = run_partflow(case, n, arm, s0 + d1, s0, threads, tag + "-a")
    b = run_partflow(case, n, arm, s0 + d2, s0, threads, tag + "-b")
    per_step = (b["wall_time_s"] - a["wall_time_s"]) / (b["steps"] - a["steps"])
    if per_step <= 0:  # the longer run was faster: other load on the machine swamped the difference
        print(f"  warning: {tag}: non-positive time difference, repetition unusable", flush=True)
        per_step = float("nan")
    cpu_per_step = (b["cpu_time_s"] - a["cpu_time_s"]) / (b["steps"] - a["steps"])
    st = b["stress"]["inertial"]
    comps = ("xx", "yy", "zz", "xy") if dim(case) == 3 else ("xx", "yy", "xy")
    return dict(per_step=per_step, cpu_per_step=cpu_per_step, steps=b["steps"] - a["steps"], derived=b["derived"],
                box=b["box"], contacts=b["coordination_number"]["mean"] * n / 2, max_rss_bytes=b["max_rss_bytes"],
                stress={c: (st[c]["mean"], st[c]["stderr"]) for c in comps})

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

def partflow_start(case, n, seed):
    """partflow's initial state of this seed (2D: run.initial = "hexagonal", the lattice with random
    fluctuation velocities of magnitude 0.5 gammadot d, zero total momentum): a 0.05-strain run whose first
    snapshot (snapshots.dump, step 0, 12 significant digits) is read back. Returns (L_x, L_y, disks), disks
    (x, y, v_x, v_y, w_z) in partflow's frame (imposed profile gammadot (y - L_y/2))."""
    tag = f"{case}-{n}-start-s{seed}"
    path, d = os.path.join(TMP, tag + ".toml"), os.path.join(TMP, tag)
    cfg = partflow_cfg(case, n, "radius").replace(
        "fluctuation = 0.5\n", f"fluctuation = 0.5\nstrain = 0.05\nseed = {seed}\n").replace(
        "[output]\n", "[output]\nsnapshot_interval = 1.0\n")
    open(path, "w").write(cfg)
    p = subprocess.run([PARTFLOW, "run", path, "--out", d, "--force", "--quiet", "--threads", "1"],
                       capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"partflow failed ({tag}): {p.stderr}")
    lines = open(os.path.join(d, "snapshots.dump")).read().splitlines()
    count = int(lines[3])
    (xlo, xhi, tilt), (ylo, yhi, _) = (map(float, lines[k].split()) for k in (5, 6))
    if tilt != 0.0:
        raise SystemExit(f"partflow start ({tag}): the first snapshot has a tilt {tilt}, expected 0")
    cols = lines[8].split()[2:]  # ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius
    rows = sorted((list(map(float, l.split())) for l in lines[9:9 + count]), key=lambda r: r[0])
    at = {c: cols.index(c) for c in ("x", "y", "vx", "vy", "omegaz")}
    subprocess.run(["rm", "-rf", d, path])
    return xhi - xlo, yhi - ylo, [tuple(r[at[c]] for c in ("x", "y", "vx", "vy", "omegaz")) for r in rows]


def disk_data(path, Lx, Ly, tilt, disks, title):
    """LAMMPS data file of disks of diameter 1 (z = 0, z extent -0.5..0.5) in the cell [0, L_x) x [0, L_y)
    with tilt xy; disks: (x, y, v_x, v_y, w_z), velocities in LAMMPS' frame."""
    with open(path, "w") as f:
        f.write(f"{title}\n\n{len(disks)} atoms\n1 atom types\n0 {Lx!r} xlo xhi\n0 {Ly!r} ylo yhi\n"
                f"-0.5 0.5 zlo zhi\n{tilt!r} 0 0 xy xz yz\n\nAtoms # sphere\n\n")
        for i, q in enumerate(disks):
            f.write(f"{i + 1} 1 1.0 1.0 {q[0]!r} {q[1]!r} 0.0\n")
        f.write("\nVelocities\n\n")
        for i, q in enumerate(disks):
            f.write(f"{i + 1} {q[2]!r} {q[3]!r} 0 0 0 {q[4]!r}\n")


def hexagonal_lammps_start(case, n, seed, dt, path):
    """The LAMMPS start of a 2D run: partflow's own initial state of the same seed (partflow_start), so
    that each repetition gives both codes the same state. v_x + gammadot L_y/2: LAMMPS' temp/deform profile
    is gammadot (y - ylo), ylo = 0, partflow's gammadot (y - L_y/2), a Galilean boost that changes no
    relative motion. Initial tilt gammadot L_y dt: fix deform sets the tilt at the end of a step, so LAMMPS'
    forces of step k see the image offset of step k - 1, partflow's (LeesEdwardsBox::advance before the
    forces) that of step k; a constant shift of the offset is no change of the physics, and with it the
    two codes' trajectories coincide until chaos separates them (bench/babic2d_probe.py)."""
    Lx, Ly, disks = partflow_start(case, n, seed)
    disk_data(path, Lx, Ly, Ly * dt, [(x, y, vx + 0.5 * Ly, vy, w) for x, y, vx, vy, w in disks],
              f"partflow vs_lammps: partflow's hexagonal start, seed {seed}")
    return Lx, Ly


def pair_lines(case, style, derived):
    """LAMMPS pair commands with partflow's coefficients (derived block of summary.json, d = 1).
    Linear: F_n = k delta - gamma_n m_eff v_n, so gamma_n = C_n / m_eff (mass_velocity damping; gran/*
    styles damp the same way). Hertz: LAMMPS multiplies spring and dashpot by sqrt(delta R_eff), with
    R_eff = d/4 for equal spheres = (d/2) f, so k_n = 2k/d, k_t = 2K_s/d, gamma_n = 2 C_n/(d m_eff);
    pair granular: normal hertz, damping viscoelastic (a m_eff gamma_n, a = sqrt(delta R_eff)), tangential
    mindlin with a given k_t (k_t a, displacement history). No tangential dashpot; mu = 0.5."""
    k, ks, cn, m = derived["stiffness"], derived["tangential_stiffness"], derived["damping_coefficient"], derived["mass"]
    meff = 0.5 * m
    if case == "hertz":
        kn, kt, gn = 2 * k / DIAMETER, 2 * ks / DIAMETER, 2 * cn / (DIAMETER * meff)
        if style == "granular":
            return (f"pair_style granular\npair_coeff * * hertz {kn!r} {gn!r} tangential mindlin {kt!r} 0.0 {MU} "
                    f"damping viscoelastic")
        return f"pair_style gran/hertz/history {kn!r} {kt!r} {gn!r} 0.0 {MU} 0\npair_coeff * *"
    gn = cn / meff
    if style == "granular":
        return (f"pair_style granular\npair_coeff * * hooke {k!r} {gn!r} tangential linear_history {ks!r} 0.0 {MU} "
                f"damping mass_velocity")
    return f"pair_style gran/hooke/history {k!r} {ks!r} {gn!r} 0.0 {MU} 0\npair_coeff * *"


def lammps_input(case, style, derived, s0, d2, contacts=True):
    m = derived["mass"]
    dt = derived["dt"]
    chunk = round(CHUNK / dt)
    warm_chunks = max(1, round((s0 - (GROW if dim(case) == 3 else 0.0)) / CHUNK))
    meas_chunks = max(1, round(d2 / CHUNK))
    every = max(1, round(SAMPLE / dt))
    pair = pair_lines(case, style, derived)
    # One flip-check-and-run block, repeated by a loop.
    block = lambda name, count, steps=chunk: f"""variable {name} loop {count}
label {name}_top
if "$(xy) > $(0.5*lx - 0.5*{CHUNK}*ly)" then "change_box all xy delta $(-lx) units box"
run {steps}
next {name}
jump SELF {name}_top
"""
    if dim(case) == 3:
        grow_steps = round(GROW / dt)
        grow_chunks = max(1, math.ceil(grow_steps / chunk))
        grow_chunk = math.ceil(grow_steps / grow_chunks)  # growth over the same strain as partflow's
        k, meff = derived["stiffness"], 0.5 * m
        gamma_n = derived["damping_coefficient"] / meff
        start = f"""# growth from d = 1/2 to 1 at constant mass (partflow random-grow), with pair granular hooke and a
# fixed cutoff (the list must cover the final size while radii grow). The pair style comes before
# fix deform: its history fix must precede a fix that migrates atoms.
pair_style granular
pair_coeff * * hooke {k!r} {gamma_n!r} tangential linear_history {k!r} 0.0 {MU} damping mass_velocity cutoff 1.0
fix integrate all nve/sphere
fix shear all deform 1 xy erate 1.0 remap v flip no
{THERMO}
variable dia equal 0.5+0.5*step/{grow_chunks * grow_chunk}
fix grow all adapt 1 atom diameter v_dia mass no
{block("g", grow_chunks, grow_chunk)}unfix grow
set type 1 diameter 1.0
set type 1 mass {m!r}
unfix shear
{pair}
fix shear all deform 1 xy erate 1.0 remap v flip no
"""
    else:
        # 2D: disks (fix nve/sphere disc: I = m R^2/2, partflow's disk inertia; without it LAMMPS integrates
        # spheres, I = 2/5 m R^2), motion kept in the plane by fix enforce2d; partflow's own initial state
        # of the same repetition (hexagonal_lammps_start).
        start = f"""{pair}
fix integrate all nve/sphere disc
fix plane all enforce2d
fix shear all deform 1 xy erate 1.0 remap v flip no
{THERMO}
"""
    return f"""# generated by bench/vs_lammps.py: case {case}, {style}
units lj
atom_style sphere 1
dimension {dim(case)}
boundary p p p
newton on
comm_modify vel yes
box tilt large
read_data data.lmp
set type 1 mass {m!r}
timestep {dt!r}
neighbor {SKIN} bin
neigh_modify delay 0 every 1 check yes
{start}{block("w", warm_chunks)}
fix stress all ave/time {every} 1 {every} c_press[1] c_press[2] c_press[3] c_press[4] file stress.dat
print "MEASURE_BEGIN"
{block("m", meas_chunks)}
print "MEASURE_END"
""" + (f"""unfix stress
# contact count (not timed): one more chunk sampling contact/atom
compute cnt all contact/atom
compute csum all reduce sum c_cnt
fix contacts all ave/time {every} 1 {every} c_csum file contacts.dat
{block("c", 1)}""" if contacts else "")


THERMO = """compute tdef all temp/deform
compute press all pressure tdef
thermo_style custom step atoms temp c_press[1] c_press[2] c_press[4] xy
thermo_modify temp tdef
thermo 100000"""


def run_lammps(case, style, n, derived, box, ranks, tag, win=None, contacts=True):
    s0, d1, d2, _ = win or windows(case, n)
    d = os.path.join(TMP, tag)
    os.makedirs(d, exist_ok=True)
    seed = 1000 + len(tag) + 7 * rep_of(tag)
    if dim(case) == 3:
        random_start(n, box[0], seed, os.path.join(d, "data.lmp"))
    else:  # the state partflow starts from in the same repetition (run_partflow: seed = repetition + 1)
        cell = hexagonal_lammps_start(case, n, rep_of(tag) + 1, derived["dt"], os.path.join(d, "data.lmp"))
        if any(abs(a - b) > 1e-9 * b for a, b in zip(cell, box)):
            raise SystemExit(f"{tag}: partflow's start cell {cell} differs from the run's {box}")
    open(os.path.join(d, "in.lmp"), "w").write(lammps_input(case, style, derived, s0, d2, contacts))
    lmp = [LMP, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"]
    if ranks > 1:  # peak RSS of every rank (each under its own /usr/bin/time), summed
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), "sh", "-c",
               f'exec {TIME} -f %M -o mem.$OMPI_COMM_WORLD_RANK "$0" "$@"'] + lmp
    else:
        cmd = [TIME, "-f", "%M", "-o", "mem.0"] + lmp
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run(cmd, cwd=d, capture_output=True, text=True, env=env)
    log = open(os.path.join(d, "log.lammps")).read() if os.path.exists(os.path.join(d, "log.lammps")) else ""
    if p.returncode or "MEASURE_END" not in log:
        raise SystemExit(f"LAMMPS failed ({tag}, {d}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}\n{log[-3000:]}")
    meas = log[log.index("MEASURE_BEGIN"):log.index("MEASURE_END")]
    loops = [(float(t), int(s)) for t, s in re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", meas)]
    t = sum(x for x, _ in loops)
    steps = sum(s for _, s in loops)
    # CPU time of rank 0: LAMMPS prints "x% CPU use" (CPU time / wall time) after each loop.
    cpu_pct = [float(c) for c in re.findall(r"([0-9.]+)% CPU use", meas)]
    cpu = sum(x * c / 100.0 for (x, _), c in zip(loops, cpu_pct)) if len(cpu_pct) == len(loops) else float("nan")
    rows = [list(map(float, l.split()[1:])) for l in open(os.path.join(d, "stress.dat")) if not l.startswith("#")]
    # LAMMPS pressure tensor P (compression positive); partflow reports xx = P_xx, yy = P_yy, zz = P_zz and
    # xy = -P_xy (shear resistance, positive). Units: rho = d = gammadot = 1, so the inertial scaling is 1
    # (2D: rho per unit area, stress per unit length, LAMMPS' 2D pressure divides by the area).
    comps = {"xx": [r[0] for r in rows], "yy": [r[1] for r in rows], "xy": [-r[3] for r in rows]}
    if dim(case) == 3:
        comps["zz"] = [r[2] for r in rows]
    stress = {c: block_mean(v) for c, v in comps.items()}
    builds = re.findall(r"Neighbor list builds = (\d+)", meas)
    csum = [float(l.split()[1]) for l in open(os.path.join(d, "contacts.dat")) if not l.startswith("#")] \
        if contacts else [float("nan")]
    rss = sum(int(open(os.path.join(d, f"mem.{r}")).read().split()[-1]) for r in range(ranks)) * 1024
    subprocess.run(["rm", "-rf", d])
    return dict(per_step=t / steps, cpu_per_step=cpu / steps, steps=steps, stress=stress,
                contacts=statistics.mean(csum) / 2, max_rss_bytes=rss,
                steps_per_build=steps / max(1, sum(int(b) for b in builds)))


def block_mean(v, blocks=10):
    """Mean and standard error from `blocks` contiguous block means."""
    nb = len(v) // blocks
    means = [statistics.mean(v[i * nb:(i + 1) * nb]) for i in range(blocks)]
    return statistics.mean(v), statistics.stdev(means) / math.sqrt(blocks)

def div(a, b):
    """a / b, nan where b is 0 or nan (a miniature run's CPU-time difference can be 0)."""
    return a / b if b == b and b != 0 else float("nan")


def mstd(x):
    """Mean and sample sd of the finite values (a repetition swamped by other load gives nan)."""
    x = [v for v in x if v == v]
    if not x:
        return (float("nan"), float("nan"))
    return (statistics.mean(x), statistics.stdev(x) if len(x) > 1 else float("nan"))

def fmt(ms, f="%.3g"):
    m, s = ms
    return (f % m) + ("" if s != s else " ± " + (f % s))


def par_sizes(case, sizes):
    if not PARALLEL:
        return []
    if dim(case) == 2:
        return [n for n in sizes if n >= 1000]
    if PAR_SIZES == "all":
        return sizes
    if PAR_SIZES:
        return [int(x) for x in PAR_SIZES.split()]
    return [max(sizes)]


def table(case, n, configs, runs, reps, s0, d1, d2):
    comps = ("xy", "yy", "xx", "zz") if dim(case) == 3 else ("xy", "yy", "xx")
    print(f"\n{case}, N = {n}: steady phase after strain {s0}; timed {d2 - d1:g} (partflow) / {d2:g} (LAMMPS) "
          f"strain; stresses averaged over {d2:g} strain; {reps} repetitions (mean ± sd)")
    print("| code | ranks/threads | wall us/step | ns/contact-step (wall) | particle-steps/s (wall) | "
          "partflow speed-up (wall) | CPU us/step | partflow speed-up (CPU) | contacts | max RSS B/particle | "
          + " | ".join(f"tau_{c}" for c in comps) + " |")
    print("|---" * (10 + len(comps)) + "|")
    for (code, par) in configs:
        v = runs[(code, par)]
        # the partflow variant with this style's conventions, else (ARMS without it) any partflow variant
        refc = next((c for c in (MATCH.get(code, code), "partflow", "partflow-cp") if (c, par) in runs), None)
        ref = runs.get((refc, par))
        # speed-up per repetition (same repetition, adjacent in time), then mean ± sd
        lammps = not code.startswith("partflow")
        ratio = [div(b["per_step"], a["per_step"]) for a, b in zip(ref, v)] if lammps else None
        cratio = [div(b["cpu_per_step"], a["cpu_per_step"]) for a, b in zip(ref, v)] if lammps else None
        def st(c):
            # Standard error of the mean over the repetitions (independent runs): the larger of the scatter
            # of the run means / sqrt(reps) and the runs' own block errors / sqrt(reps). The block error
            # alone (10 blocks of one run) was half the seed-to-seed scatter in 2D (bench/babic2d_probe.py).
            means = [x["stress"][c][0] for x in v]
            block = math.sqrt(statistics.mean(x["stress"][c][1] ** 2 for x in v) / len(v))
            scatter = statistics.stdev(means) / math.sqrt(len(v)) if len(v) > 1 else 0.0
            return statistics.mean(means), max(block, scatter)
        name = PF_LABEL.get(code, code) + (f" (vs {PF_LABEL.get(refc, refc)})" if lammps else "")
        print(f"| {name} | {par} | {fmt(mstd([1e6 * x['per_step'] for x in v]), '%.1f')} | "
              f"{fmt(mstd([1e9 * div(x['per_step'], x['contacts']) for x in v]), '%.1f')} | "
              f"{fmt(mstd([n / x['per_step'] / 1e6 for x in v]), '%.3f')} M | "
              f"{fmt(mstd(ratio), '%.2f') + 'x' if ratio else '-'} | "
              f"{fmt(mstd([1e6 * x['cpu_per_step'] for x in v]), '%.1f')} | "
              f"{fmt(mstd(cratio), '%.2f') + 'x' if cratio else '-'} | "
              f"{fmt(mstd([x['contacts'] for x in v]), '%.0f')} | "
              f"{fmt(mstd([x['max_rss_bytes'] / n for x in v]), '%.0f')} | "
              + " | ".join(fmt(st(c)) for c in comps) + " |")
    print("(time ± : sample sd over repetitions; speed-up = LAMMPS time / time of the partflow variant with the same "
          "conventions, same repetition; ns/contact-step = wall time per step / mean contacts (each code counts its "
          "own: partflow z N/2, LAMMPS contact/atom); CPU columns use process CPU time, meaningful for 1 thread/rank; "
          "max RSS: peak resident memory of the whole process (summed over ranks) / N, binary and libraries "
          "included; stress ± : standard error of the mean over the repetitions, the larger of sd(run means)/sqrt(reps) "
          "and the runs' block errors/sqrt(reps), in rho d^2 gammadot^2)")


def main():
    results = []
    for case in CASES:
        sizes = SIZES_2D if dim(case) == 2 else SIZES
        par = par_sizes(case, sizes)
        for n in sizes:
            s0, d1, d2, reps = windows(case, n)
            pf = [(PF_CODE[a], 1) for a in ARMS]
            configs = pf + [(s, 1) for s in lammps_styles(case)]
            if n in par:
                configs += [(c, 2) for c, _ in pf] + [(s, 2) for s in lammps_styles(case)]
            runs = {c: [] for c in configs}
            derived = box = None
            arm_of = {v: k for k, v in PF_CODE.items()}
            for r in range(reps):
                order = configs if r % 2 == 0 else list(reversed(configs))
                if derived is None:  # partflow first once: LAMMPS takes its coefficients from summary.json
                    order = sorted(order, key=lambda c: not c[0].startswith("partflow"))
                for code, p in order:
                    tag = f"{case}-{n}-{code.replace('/', '_')}-p{p}-r{r}"
                    if code.startswith("partflow"):
                        res = partflow_case(case, n, arm_of[code], p, tag)
                        derived, box = res["derived"], res["box"]
                    else:
                        res = run_lammps(case, code, n, derived, box, p, tag)
                    runs[(code, p)].append(res)
                    print(f"  {case} N={n} rep {r} {code} x{p}: {1e6 * res['per_step']:.1f} us/step, "
                          f"{res['contacts']:.0f} contacts, {res['max_rss_bytes'] / 2**20:.1f} MiB", flush=True)
            results.append(dict(case=case, N=n, windows=dict(S0=s0, d1=d1, d2=d2, reps=reps), derived=derived,
                                runs={f"{c}|{p}": v for (c, p), v in runs.items()}))
            table(case, n, configs, runs, reps, s0, d1, d2)
        # marginal memory per particle: slope of peak RSS between the smallest and largest N, 1 thread/rank
        if len(sizes) > 1:
            lo, hi = [r for r in results if r["case"] == case and r["N"] in (min(sizes), max(sizes))]
            print(f"\n{case}: marginal peak memory (slope of max RSS, N = {lo['N']} -> {hi['N']}, 1 thread/rank):")
            for key in hi["runs"]:
                if key.endswith("|1") and key in lo["runs"]:
                    a = statistics.mean(x["max_rss_bytes"] for x in lo["runs"][key])
                    b = statistics.mean(x["max_rss_bytes"] for x in hi["runs"][key])
                    print(f"  {key[:-2]}: {(b - a) / (hi['N'] - lo['N']):.0f} bytes/particle")
    json.dump(results, open(os.path.join(OUT, "vs_lammps.json"), "w"), indent=1)
    subprocess.run(["rm", "-rf", TMP])


if __name__ == "__main__":
    main()
