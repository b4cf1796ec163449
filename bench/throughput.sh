#!/usr/bin/env bash
# Whole-run throughput of the partflow binary in steady simple shear.
#
#   bash bench/throughput.sh            # quick (about 4 minutes on a quiet 2-core machine)
#   bash bench/throughput.sh --long     # longer windows and more repetitions
#   THREADS="1 2" bash bench/throughput.sh   # thread counts for N >= 8000 (default "1 2")
#
# Cases (docs/performance.md):
#   3D nu = 0.6, linear + tangential history, mu = 0.5, e = 0.7, k* = 1e4,
#      K_s = K_n, dt = T_bc/50, random-grow start, N = 1000, 8000, 27000
#   2D C = 0.8, B = 0.01 (Babic 1990 defaults, e = 0.8, mu = 0.5), hexagonal
#      start, N = 1000 and Babic's N = 30
# Growth and warm-up are excluded by differencing: every repetition runs the
# same case twice, to strain S0 + d1 and S0 + d2 (both with warmup_strain =
# S0), and the steady cost per step is (wall_2 - wall_1) / (steps_2 - steps_1),
# with wall = summary.json wall_time_s (set-up + stepping + sampling inside the
# binary). Contacts per step come from summary.json coordination_number * N/2
# of the longer run; peak memory is /usr/bin/time -v's maximum RSS of the
# longer run. Results: a table on stdout and build-bench/results/throughput.json.
set -euo pipefail
source "$(dirname "$0")/common.sh"
MODE=quick
[ "${1:-}" = "--long" ] && MODE=long
ensure_build
OUT="${OUT:-$BUILD/results}"
mkdir -p "$OUT"
echo "machine: $(machine_line)"
echo "partflow: $("$PARTFLOW" --version) ($BUILD, $(grep -m1 CMAKE_BUILD_TYPE: "$BUILD/CMakeCache.txt" | cut -d= -f2))"
MODE=$MODE PARTFLOW="$PARTFLOW" OUT="$OUT" THREADS="${THREADS:-1 2}" NPROC="$(nproc)" python3 - <<'PY'
import json, os, re, statistics, subprocess, tempfile

mode, exe, out = os.environ["MODE"], os.environ["PARTFLOW"], os.environ["OUT"]
threads_big = [int(t) for t in os.environ["THREADS"].split() if int(t) <= int(os.environ["NPROC"])] or [1]

def cfg3d(n, grow):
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
[shear]
rate = 1.0
[run]
initial = "random-grow"
grow_strain = {grow}
fluctuation = 0.5
"""

def cfg2d(n):
    return f"""[system]
dimension = 2
particles = {n}
solid_fraction = 0.8
[contact]
model = "linear"
B = 0.01
restitution = 0.8
friction = 0.5
tangential_stiffness_ratio = 0.8
[shear]
rate = 1.0
[run]
initial = "hexagonal"
fluctuation = 0.5
"""

# (label, dim, N, config, S0, d1, d2, repetitions)
if mode == "quick":
    cases = [("3D nu=0.6", 3, 1000, cfg3d(1000, 0.5), 1.0, 0.25, 1.25, 3),
             ("3D nu=0.6", 3, 8000, cfg3d(8000, 0.5), 1.0, 0.2, 0.7, 2),
             ("3D nu=0.6", 3, 27000, cfg3d(27000, 0.5), 1.0, 0.1, 0.4, 1),
             ("2D C=0.8", 2, 1000, cfg2d(1000), 2.0, 0.5, 2.5, 3),
             ("2D Babic", 2, 30, cfg2d(30), 10.0, 5.0, 45.0, 3)]
else:
    cases = [("3D nu=0.6", 3, 1000, cfg3d(1000, 1.0), 3.0, 0.5, 4.5, 5),
             ("3D nu=0.6", 3, 8000, cfg3d(8000, 1.0), 3.0, 0.5, 2.5, 3),
             ("3D nu=0.6", 3, 27000, cfg3d(27000, 1.0), 3.0, 0.5, 1.5, 3),
             ("2D C=0.8", 2, 1000, cfg2d(1000), 5.0, 1.0, 9.0, 5),
             ("2D Babic", 2, 30, cfg2d(30), 10.0, 10.0, 110.0, 5)]

tmp = tempfile.mkdtemp(prefix="pf-throughput-")

def run(cfg, strain, s0, threads, tag):
    path = os.path.join(tmp, tag + ".toml")
    open(path, "w").write(cfg + f"strain = {strain}\nwarmup_strain = {s0}\n")
    d = os.path.join(tmp, tag)
    p = subprocess.run(["/usr/bin/time", "-v", exe, "run", path, "--out", d, "--force", "--quiet",
                        "--threads", str(threads)], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"partflow failed ({tag}):\n{p.stdout}\n{p.stderr}")
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    cpu = sum(float(x) for x in re.findall(r"(?:User|System) time \(seconds\): ([0-9.]+)", p.stderr))
    s = json.load(open(os.path.join(d, "summary.json")))
    s["cpu_time_s"] = cpu
    return s, rss_kb

rows = []
for label, dim, n, cfg, s0, d1, d2, reps in cases:
    for th in (threads_big if n >= 8000 else [1]):
        per_step, cpu_step, z, rss, builds = [], [], [], [], []
        for r in range(reps):
            tag = f"{dim}d-{n}-t{th}-r{r}"
            a, _ = run(cfg, s0 + d1, s0, th, tag + "-a")
            b, rss_kb = run(cfg, s0 + d2, s0, th, tag + "-b")
            dsteps = b["steps"] - a["steps"]
            dw = (b["wall_time_s"] - a["wall_time_s"]) / dsteps
            if dw <= 0:  # the longer run was faster: other load on the machine swamped the difference
                print(f"  warning: {tag}: non-positive time difference, repetition unusable", flush=True)
                dw = float("nan")
            per_step.append(dw)
            cpu_step.append((b["cpu_time_s"] - a["cpu_time_s"]) / dsteps)
            z.append(b["coordination_number"]["mean"])
            rss.append(rss_kb)
            builds.append(dsteps / max(1, b["neighbor_builds"] - a["neighbor_builds"]))
        ps = [n / t for t in per_step]
        contacts = statistics.mean(z) * n / 2
        row = dict(case=label, dim=dim, N=n, threads=th, reps=reps, strain_window=d2 - d1,
                   steps_window=dsteps, us_per_step=1e6 * statistics.mean(per_step),
                   us_per_step_sd=1e6 * (statistics.stdev(per_step) if reps > 1 else float("nan")),
                   cpu_us_per_step=1e6 * statistics.mean(cpu_step),
                   cpu_us_per_step_sd=1e6 * (statistics.stdev(cpu_step) if reps > 1 else float("nan")),
                   particle_steps_per_s=statistics.mean(ps),
                   particle_steps_per_s_sd=statistics.stdev(ps) if reps > 1 else float("nan"),
                   coordination=statistics.mean(z), contacts=contacts,
                   contacts_per_s=contacts * statistics.mean(ps) / n,
                   steps_per_build=statistics.mean(builds),
                   max_rss_mib=max(rss) / 1024, rss_bytes_per_particle=max(rss) * 1024 / n,
                   dt=b["derived"]["dt"])
        rows.append(row)
        print(f"  done: {label} N={n} threads={th}: {row['us_per_step']:.1f} us/step", flush=True)

# Marginal memory per particle: slope of max RSS between the smallest and largest 3D single-thread runs.
r3 = sorted([r for r in rows if r["dim"] == 3 and r["threads"] == 1], key=lambda r: r["N"])
marg = (r3[-1]["max_rss_mib"] - r3[0]["max_rss_mib"]) * 1048576 / (r3[-1]["N"] - r3[0]["N"]) if len(r3) > 1 else float("nan")

def pm(v, sd, fmt):
    return (fmt % v) + ("" if sd != sd else " ± " + (fmt % sd))

print()
print(f"mode {mode}; mean ± sample standard deviation over repetitions (reps column); us/step is wall time, "
      "CPU us/step the process CPU time (user + system, all threads) per step")
print("load average at the end: " + open("/proc/loadavg").read().split()[0] + " (other processes on the machine inflate wall times)")
hdr = ("case", "N", "thr", "reps", "steps", "us/step", "CPU us/step", "particle-steps/s", "z", "contacts/s", "steps/build", "maxRSS MiB", "B/particle")
print("| " + " | ".join(hdr) + " |")
print("|" + "---|" * len(hdr))
for r in rows:
    print(f"| {r['case']} | {r['N']} | {r['threads']} | {r['reps']} | {r['steps_window']} | "
          f"{pm(r['us_per_step'], r['us_per_step_sd'], '%.1f')} | "
          f"{pm(r['cpu_us_per_step'], r['cpu_us_per_step_sd'], '%.1f')} | "
          f"{pm(r['particle_steps_per_s'] / 1e6, r['particle_steps_per_s_sd'] / 1e6, '%.2f')} M | "
          f"{r['coordination']:.2f} | {r['contacts_per_s'] / 1e6:.2f} M | {r['steps_per_build']:.0f} | "
          f"{r['max_rss_mib']:.1f} | {r['rss_bytes_per_particle']:.0f} |")
print(f"\nmarginal peak memory (3D, slope of max RSS from N={r3[0]['N']} to N={r3[-1]['N']}): {marg:.0f} bytes/particle")
for r in rows:
    if r["threads"] > 1:
        one = [q for q in rows if q["N"] == r["N"] and q["dim"] == r["dim"] and q["threads"] == 1]
        if one:
            print(f"speed-up {r['case']} N={r['N']} on {r['threads']} threads: "
                  f"{r['particle_steps_per_s'] / one[0]['particle_steps_per_s']:.2f}x")
json.dump(dict(mode=mode, rows=rows, marginal_rss_bytes_per_particle=marg),
          open(os.path.join(out, "throughput.json"), "w"), indent=1)
subprocess.run(["rm", "-rf", tmp])
PY
