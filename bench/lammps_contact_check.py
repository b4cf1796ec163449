"""Binary-collision check of the LAMMPS mappings used by bench/vs_lammps.py (bench/vs_lammps.sh --check).

3D: two spheres (d = 1, rho = 1, m = pi/6, I = 2/5 m R^2) collide head-on and obliquely (with spin-up by
friction) in LAMMPS with each pair style of vs_lammps.py (dimension 3, fix nve/sphere). 2D (case babic2d):
two disks (d = 1, areal rho = 1, m = pi/4, I = m R^2/2), e = 0.8, K_s/K_n = 0.8, with the set-up of
vs_lammps.py's 2D runs (dimension 2, fix nve/sphere disc, fix enforce2d, linear styles). Both in a Python
transcription of partflow's contact law
(docs/theory.md "Contact laws", "Tangential"; the same kick-drift-kick with half-step velocities as
LAMMPS fix nve/sphere). Printed per style: restitution e, contact steps, and after the oblique impact
the relative tangential velocity and the spins, each next to the partflow value with the conventions
that style has (torque arm R for gran/*, R - delta/2 for pair granular; friction cap mu |F_n| in all).

    python3 bench/lammps_contact_check.py [LMP [PARTFLOW]]   # LMP defaults to lmp; PARTFLOW: also the binary

With a partflow binary, the same collisions are also run by `partflow run` (two particles from a CSV file
in a 10^3 cell at y = L_y/2, where the imposed shear flow is zero for both; the oblique offset is along z,
so the shear profile never enters), and its final velocities and spins (snapshots.dump) are compared too.
In 2D (a 10 x 10 cell) the offset is along y: the velocities are lab-frame velocities that the imposed
flow does not change (it enters only through the Lees-Edwards images, which a 10 x 10 cell keeps away).
"""
import math, os, re, subprocess, sys, tempfile

LMP = sys.argv[1] if len(sys.argv) > 1 else "lmp"
PARTFLOW = sys.argv[2] if len(sys.argv) > 2 else None
K, MU = 1e4, 0.5


def set_dimension(dim):
    """Parameters of the 3D cases (e = 0.7, K_s = K_n, spheres) or of babic2d (e = 0.8, K_s = 0.8 K_n, disks)."""
    global DIM, E, KS_RATIO, M, MEFF, ZETA, CN, DT, I
    DIM = dim
    E, KS_RATIO = (0.7, 1.0) if dim == 3 else (0.8, 0.8)
    M = math.pi / 6 if dim == 3 else math.pi / 4              # rho = 1 (areal in 2D), d = 1
    MEFF = M / 2
    ZETA = -math.log(E) / math.sqrt(math.pi ** 2 + math.log(E) ** 2)
    CN = 2 * ZETA * math.sqrt(MEFF * K)                       # partflow C_n (docs/theory.md, B90 eq 7)
    DT = math.pi / math.sqrt(K / MEFF * (1 - ZETA ** 2)) / 50  # T_bc / 50
    I = (0.4 if dim == 3 else 0.5) * M * 0.25                 # sphere 2/5 m R^2, disk m R^2/2, R = 1/2


set_dimension(3)


def partflow_pair(model, arm, v0, b, steps):
    """Two spheres in the x-y plane, particle 1 at the origin, 2 approaching with velocity (-v0, 0) at
    impact parameter b (y offset). Returns (e, contact steps, dvx, dvy, w1, w2) after `steps` steps."""
    R = 0.5
    x = [[0.0, 0.0], [math.sqrt(1.02 ** 2 - b * b), b]]
    v = [[0.0, 0.0], [-v0, 0.0]]
    w = [0.0, 0.0]
    xi = [0.0, 0.0]
    touching = False
    nsteps_contact = 0

    def force():
        nonlocal xi, touching
        r = [x[1][0] - x[0][0], x[1][1] - x[0][1]]
        dist = math.hypot(*r)
        delta = 2 * R - dist
        if delta <= 0:
            xi = [0.0, 0.0]
            touching = False
            return [0.0, 0.0], 0.0, 0.0
        touching = True
        n = [r[0] / dist, r[1] / dist]
        # contact-point velocity of j relative to i: (v_j - v_i) - (R w_i + R w_j) x n  (z-spin only)
        dv = [v[1][0] - v[0][0], v[1][1] - v[0][1]]
        wsum = R * (w[0] + w[1])
        vc = [dv[0] + wsum * n[1], dv[1] - wsum * n[0]]
        vn = vc[0] * n[0] + vc[1] * n[1]
        vt = [vc[0] - vn * n[0], vc[1] - vn * n[1]]
        f = 1.0 if model == "linear" else math.sqrt(delta / 1.0)
        # spring: rotate into the tangent plane at constant length, then increment (B90 eq 5)
        mag = math.hypot(*xi)
        xs = xi[0] * n[0] + xi[1] * n[1]
        p = [xi[0] - xs * n[0], xi[1] - xs * n[1]]
        pm = math.hypot(*p)
        xi = [p[0] * mag / pm, p[1] * mag / pm] if pm > 0 else [0.0, 0.0]
        xi = [xi[0] + vt[0] * DT, xi[1] + vt[1] * DT]
        Fn = f * (K * delta - CN * vn)            # on j, along n (repulsive > 0): F_n = f (k delta - C_n v_n)
        Ft = [-f * KS_RATIO * K * xi[0], -f * KS_RATIO * K * xi[1]]
        lim = MU * abs(Fn)                        # friction_limit = "total_absolute"
        ft = math.hypot(*Ft)
        if ft > lim:
            Ft = [Ft[0] * lim / ft, Ft[1] * lim / ft]
            xi = [-Ft[0] / (f * KS_RATIO * K), -Ft[1] / (f * KS_RATIO * K)]
        F = [Fn * n[0] + Ft[0], Fn * n[1] + Ft[1]]  # force on j
        a = R - (delta / 2 if arm == "contact_point" else 0.0)
        FxN = F[0] * n[1] - F[1] * n[0]             # z of F x n
        return F, a * FxN, a * FxN                  # tau_i = (a n) x (-F) = a (F x n); tau_j = (-a n) x F = a (F x n)

    F, ti, tj = force()
    for _ in range(steps):
        for p, s in ((0, -1), (1, 1)):
            v[p] = [v[p][0] + s * F[0] * DT / (2 * M), v[p][1] + s * F[1] * DT / (2 * M)]
        w[0] += ti * DT / (2 * I)
        w[1] += tj * DT / (2 * I)
        for p in (0, 1):
            x[p] = [x[p][0] + v[p][0] * DT, x[p][1] + v[p][1] * DT]
        F, ti, tj = force()
        nsteps_contact += touching
        for p, s in ((0, -1), (1, 1)):
            v[p] = [v[p][0] + s * F[0] * DT / (2 * M), v[p][1] + s * F[1] * DT / (2 * M)]
        w[0] += ti * DT / (2 * I)
        w[1] += tj * DT / (2 * I)
    return (v[1][0] - v[0][0]) / v0, nsteps_contact, v[1][0] - v[0][0], v[1][1] - v[0][1], w[0], w[1]


def lammps_pair(pair, v0, b, steps):
    d = tempfile.mkdtemp(prefix="pf-contact-check-")
    inp = f"""units lj
atom_style sphere 1
atom_modify map array
dimension {DIM}
boundary p p p
newton on
comm_modify vel yes
region box block -5 5 -5 5 {"-5 5" if DIM == 3 else "-0.5 0.5"}
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {math.sqrt(1.02 ** 2 - b * b)!r} {b!r} 0
set group all diameter 1.0
set group all mass {M!r}
group j id 2
velocity j set {-v0!r} 0 0
neighbor 0.2 bin
neigh_modify delay 0 every 1 check yes
{pair}
{"fix integrate all nve/sphere" if DIM == 3 else "fix integrate all nve/sphere disc" + chr(10) + "fix plane all enforce2d"}
timestep {DT!r}
variable dx equal sqrt((x[2]-x[1])^2+(y[2]-y[1])^2)
variable dvx equal vx[2]-vx[1]
variable dvy equal vy[2]-vy[1]
compute om all property/atom omegaz
variable w1 equal c_om[1]
variable w2 equal c_om[2]
thermo_style custom step v_dx v_dvx v_dvy v_w1 v_w2
thermo 1
thermo_modify format float %.17g
run {steps}
"""
    open(os.path.join(d, "in.lmp"), "w").write(inp)
    subprocess.run([LMP, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"], cwd=d, check=True)
    rows = [list(map(float, l.split())) for l in open(os.path.join(d, "log.lammps"))
            if re.match(r"^\s*\d+(\s+[-+0-9.eE]+){5}\s*$", l)]
    subprocess.run(["rm", "-rf", d])
    touch = sum(1 for r in rows[1:] if r[1] < 1.0)
    last = rows[-1]
    return last[2] / v0, touch, last[2], last[3], last[4], last[5]


def partflow_binary(model, arm, v0, b, steps):
    """The same collision run by the partflow binary. Returns (dv_x/v0, nan, dv_x, dv_y, w_1, w_2) in the
    x-y frame of partflow_pair (the run's z offset and y spins rotated back: y <- z, w_z <- -w_y)."""
    d = tempfile.mkdtemp(prefix="pf-contact-check-")
    x2 = math.sqrt(1.02 ** 2 - b * b)
    if DIM == 3:
        csv = ("x,y,z,vx,vy,vz,wx,wy,wz,diameter\n5,5,5,0,0,0,0,0,0,1\n"
               f"{5 + x2!r},5,{5 + b!r},{-v0!r},0,0,0,0,0,1\n")
    else:
        csv = f"x,y,vx,vy,wz,diameter\n5,5,0,0,0,1\n{5 + x2!r},{5 + b!r},{-v0!r},0,0,1\n"
    open(os.path.join(d, "p.csv"), "w").write(csv)
    strain = steps * DT
    open(os.path.join(d, "c.toml"), "w").write(f"""[system]
dimension = {DIM}
box = {"[10.0, 10.0, 10.0]" if DIM == 3 else "[10.0, 10.0]"}
[contact]
model = "{model}"
stiffness = {K!r}
restitution = {E}
friction = {MU}
tangential_stiffness_ratio = {KS_RATIO}
friction_limit = "total_absolute"
torque_arm = "{arm}"
[shear]
rate = 1.0
[run]
initial = "file"
initial_file = "p.csv"
strain = {strain!r}
warmup_strain = 0
[output]
snapshot_interval = {strain!r}
""")
    subprocess.run([PARTFLOW, "run", "c.toml", "--out", "o", "--force", "--quiet", "--threads", "1"], cwd=d,
                   check=True, capture_output=True)
    lines = open(os.path.join(d, "o", "snapshots.dump")).read().splitlines()
    last = lines[len(lines) - 2:]                 # id type x y z vx vy vz omegax omegay omegaz radius
    p = {int(l.split()[0]): list(map(float, l.split())) for l in last}
    subprocess.run(["rm", "-rf", d])
    dvx = p[2][5] - p[1][5]
    if DIM == 2:                                  # in-plane offset: no rotation of the frame
        return dvx / v0, float("nan"), dvx, p[2][6] - p[1][6], p[1][10], p[2][10]
    dvz = p[2][7] - p[1][7]
    return dvx / v0, float("nan"), dvx, dvz, -p[1][9], -p[2][9]


def styles():
    """(name, partflow model, partflow torque arm, LAMMPS pair lines): the mappings of vs_lammps.py."""
    gn = CN / MEFF           # gamma_n of the mass_velocity / gran damping -gamma_n m_eff v_n
    kh, ksh, gnh = 2 * K, 2 * KS_RATIO * K, 2 * CN / MEFF   # Hertz: sqrt(delta R_eff) = (d/2) f, d = 1
    return [
        ("granular hooke", "linear", "contact_point",
         f"pair_style granular\npair_coeff * * hooke {K!r} {gn!r} tangential linear_history {KS_RATIO * K!r} 0.0 {MU} damping mass_velocity"),
        ("gran/hooke/history", "linear", "radius", f"pair_style gran/hooke/history {K!r} {KS_RATIO * K!r} {gn!r} 0.0 {MU} 0\npair_coeff * *"),
        ("granular hertz", "hertz", "contact_point",
         f"pair_style granular\npair_coeff * * hertz {kh!r} {gnh!r} tangential mindlin {ksh!r} 0.0 {MU} damping viscoelastic"),
        ("gran/hertz/history", "hertz", "radius", f"pair_style gran/hertz/history {kh!r} {ksh!r} {gnh!r} 0.0 {MU} 0\npair_coeff * *"),
        ("gran/hertz/history limit_damping", "hertz", "radius",
         f"pair_style gran/hertz/history {kh!r} {ksh!r} {gnh!r} 0.0 {MU} 0 limit_damping\npair_coeff * *"),
    ]


if __name__ == "__main__":
    steps = 400
    worst = 0.0
    worst_bin = 0.0
    for dim in (3, 2):
        set_dimension(dim)
        print(f"{dim}D ({'spheres, fix nve/sphere' if dim == 3 else 'disks, fix nve/sphere disc + fix enforce2d'}): "
              f"k = {K}, e = {E}, mu = {MU}, K_s/K_n = {KS_RATIO}, m = {M:.6g}, I = {I:.6g}, "
              f"dt = T_bc/50 = {DT:.6g}, C_n = {CN:.6g}")
        print("| style | case | quantity | LAMMPS | partflow law | rel. diff |" +
              (" partflow binary | rel. diff to LAMMPS |" if PARTFLOW else ""))
        print("|---|---|---|---|---|---|" + ("---|---|" if PARTFLOW else ""))
        # 2D: the linear styles of case babic2d
        for name, model, arm, pair in (styles() if dim == 3 else styles()[:2]):
            for case, b in (("head-on", 0.0), ("oblique b = 0.5 d", 0.5)):
                L = lammps_pair(pair, 1.0, b, steps)
                P = partflow_pair(model, arm, 1.0, b, steps)
                B = partflow_binary(model, arm, 1.0, b, steps) if PARTFLOW else None
                for q, i in (("e = dv_x/v0" if b == 0.0 else "dv_x/v0", 0), ("contact steps", 1), ("dv_y", 3),
                             ("w_1", 4), ("w_2", 5)):
                    if b == 0.0 and i >= 3:
                        continue
                    rel = abs(L[i] - P[i]) / max(abs(P[i]), 1e-300)
                    if "limit_damping" not in name:
                        worst = max(worst, rel)
                    cells = f"| {name} | {case} | {q} | {L[i]:.10g} | {P[i]:.10g} | {rel:.2e} |"
                    if B is not None and i != 1:
                        relb = abs(B[i] - L[i]) / max(abs(L[i]), 1e-300)
                        if "limit_damping" not in name:
                            worst_bin = max(worst_bin, relb)
                        cells += f" {B[i]:.10g} | {relb:.2e} |"
                    elif B is not None:
                        cells += " - | - |"
                    print(cells)
    print(f"largest relative difference, 3D and 2D (without the limit_damping row): {worst:.2e}" +
          (f"; partflow binary vs LAMMPS: {worst_bin:.2e}" if PARTFLOW else ""))
    # pair granular is the same law to round-off; gran/* project the spring without restoring its
    # length (partflow and pair granular keep it), a difference of order (rotation per step)^2.
    # (the binary's snapshots.dump prints 12 significant digits)
    if worst > 1e-6 or worst_bin > 1e-6:
        raise SystemExit("contact check: a LAMMPS mapping differs from partflow's law by more than 1e-6")
