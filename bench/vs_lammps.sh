#!/usr/bin/env bash
# partflow vs LAMMPS (and LIGGGHTS) on the same sheared granular systems (docs/performance.md).
#
#   bash bench/vs_lammps.sh                 # 3D linear, N = 1000 and 8000, single core (about 5-6 minutes)
#   bash bench/vs_lammps.sh --parallel      # also 2 MPI ranks vs partflow --threads 2 (largest N)
#   bash bench/vs_lammps.sh --hertz         # adds the Hertz case (CASES="linear hertz")
#   bash bench/vs_lammps.sh --2d            # adds Babic's 2D disks, N = 30 and 1000 (CASES="... babic2d")
#   bash bench/vs_lammps.sh --all --parallel   # linear, hertz, babic2d, 1 and 2 cores
#   bash bench/vs_lammps.sh --check         # only the binary-collision check of the mappings (seconds, after the build)
#   bash bench/vs_lammps.sh --liggghts      # also bench/liggghts_probe.sh (LIGGGHTS and Lees-Edwards)
#   SIZES="1000 8000 27000" REPS=5 bash bench/vs_lammps.sh --long   # --long: all 3D sizes on 2 cores too
#   CASES="hertz babic2d" ARMS=radius PAR_SIZES="1000 8000" ... (see bench/vs_lammps.py)
#
# System (case linear): spheres d = 1, rho = 1, nu = 0.6, gammadot = 1, linear spring k = k* rho d^3
# gammadot^2 = 1e4, normal dashpot from e = 0.7 via the reduced mass (LAMMPS gamma_n = C_n / m_eff),
# tangential spring K_s = k (no tangential dashpot), mu = 0.5, dt = T_bc/50, neighbour skin 0.2 d
# (SKIN=... to change). Case hertz: the same with partflow model = "hertz"; case babic2d: Babic's
# disks (C = 0.8, B = 0.01, e = 0.8, mu = 0.5, K_s/K_n = 0.8), hexagonal start, LAMMPS dimension 2 with
# fix nve/sphere disc (I = m R^2/2) and fix enforce2d.
# Conventions: LAMMPS caps friction at mu |F_n| of the total normal force (partflow friction_limit =
# "total_absolute"); gran/hooke/history and gran/hertz/history apply the tangential force with arm R
# (partflow torque_arm = "radius"), pair granular with R - delta/2 ("contact_point"). partflow runs in
# both variants (ARMS), each LAMMPS style is compared with its own; bench/lammps_contact_check.py
# (run first, a failure stops the benchmark) shows on binary collisions that partflow and each mapped
# LAMMPS style give the same collision to 1e-12 (pair granular; the dump's 12 digits) and 1e-7
# (gran/*: their spring is projected without keeping its length). both partflow variants run the
# SIMD force pass where the CPU has AVX-512 (it implements both arms and the total_absolute cap).
# Both codes start from their own random configuration in 3D: particles inserted at half size
# (partflow random-grow; LAMMPS: a random sequential insertion written by the script) and grown to
# full size while shearing, then sheared to steady state; 2D: LAMMPS starts from partflow's own initial
# state of the same repetition (hexagonal lattice and velocities, read from a 0.05-strain partflow run's
# snapshots.dump), then both are sheared for 5 strain before the averages (bench/babic2d_probe.py).
# Only the steady phase is timed and averaged. partflow timing: difference of two runs of different
# length (bench/throughput.sh explains); LAMMPS timing: the summed "Loop time" of the measuring runs.
# Both sample the stress every 0.01 strain during the timed phase. Contacts: partflow z N/2, LAMMPS
# compute contact/atom over one more (untimed) chunk. Peak memory: /usr/bin/time %M per process
# (per rank, summed).
# Lees-Edwards in LAMMPS: triclinic box, fix deform xy erate 1 remap v flip no, box tilt
# large, flipped by hand between runs of 0.2 strain (change_box xy delta -Lx when the tilt
# would exceed Lx/2 + 0.1 Ly), comm_modify vel yes.
# The repetitions alternate the order of the codes. Results on stdout and in
# build-bench/results/vs_lammps.json.
set -euo pipefail
source "$(dirname "$0")/common.sh"
PARALLEL=0; MODE=quick; EXTRA=""; CHECK=0; LIGGGHTS=0
for a in "$@"; do
  case "$a" in
    --parallel) PARALLEL=1 ;;
    --long) MODE=long ;;
    --hertz) EXTRA="$EXTRA hertz" ;;
    --2d) EXTRA="$EXTRA babic2d" ;;
    --all) EXTRA="$EXTRA hertz babic2d" ;;
    --check) CHECK=1 ;;
    --liggghts) LIGGGHTS=1 ;;
    *) echo "usage: bash bench/vs_lammps.sh [--parallel] [--long] [--hertz] [--2d] [--all] [--check] [--liggghts]" >&2
       exit 2 ;;
  esac
done
apt_need lammps openmpi-bin time python3
LMP=$(command -v lmp || command -v lmp_serial || command -v lmp_mpi)
echo "LAMMPS: $("$LMP" -h | grep -m1 -o 'Simulator - .*' | sed 's/Simulator - //') ($LMP)"
ensure_build
echo "contact check (binary collisions in LAMMPS and partflow, bench/lammps_contact_check.py):"
if [ "$CHECK" = 1 ]; then
  python3 "$ROOT/bench/lammps_contact_check.py" "$LMP" "$PARTFLOW"
  exit 0
fi
python3 "$ROOT/bench/lammps_contact_check.py" "$LMP" "$PARTFLOW" | tail -1
OUT="${OUT:-$BUILD/results}"
mkdir -p "$OUT"
[ "$LIGGGHTS" = 1 ] && OUT="$OUT" bash "$ROOT/bench/liggghts_probe.sh"
CASES="${CASES:-linear$EXTRA}"
echo "machine: $(machine_line)"
echo "partflow: $("$PARTFLOW" --version) ($BUILD)"
echo "cases: $CASES"
MODE=$MODE PARALLEL=$PARALLEL PARTFLOW="$PARTFLOW" LMP="$LMP" OUT="$OUT" CASES="$CASES" \
  python3 "$ROOT/bench/vs_lammps.py"
