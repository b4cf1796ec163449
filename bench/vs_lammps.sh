#!/usr/bin/env bash
# partflow vs LAMMPS on the same 3D sheared granular system (docs/performance.md).
#
#   bash bench/vs_lammps.sh                 # N = 1000 and 8000, single core (about 4-5 minutes)
#   bash bench/vs_lammps.sh --parallel      # also 2 MPI ranks vs partflow --threads 2 (largest N)
#   SIZES="1000 8000 27000" REPS=5 bash bench/vs_lammps.sh --long
#
# System: spheres d = 1, rho = 1, nu = 0.6, gammadot = 1, linear spring k = k* rho d^3 gammadot^2
# = 1e4, normal dashpot from e = 0.7 via the reduced mass (LAMMPS gamma_n = C_n / m_eff),
# tangential spring K_s = k (no tangential dashpot), mu = 0.5 capped by the total normal force
# (partflow --set contact.friction_limit=total), dt = T_bc/50, neighbour skin 0.2 d (SKIN=... to change).
# Both codes start from their own random configuration: particles inserted at half size
# (partflow random-grow; LAMMPS: a random sequential insertion written by this script) and
# grown to full size while shearing, then sheared to steady state; only the steady phase
# is timed and averaged. partflow timing: difference of two runs of different length
# (bench/throughput.sh explains); LAMMPS timing: the summed "Loop time" of the measuring
# runs. Both sample the stress every 0.01 strain during the timed phase.
# Lees-Edwards in LAMMPS: triclinic box, fix deform xy erate 1 remap v flip no, box tilt
# large, flipped by hand between runs of 0.2 strain (change_box xy delta -Lx when the tilt
# would exceed Lx/2 + 0.1 Ly), comm_modify vel yes.
# The repetitions alternate the order of the three codes. Results on stdout and in
# build-bench/results/vs_lammps.json.
set -euo pipefail
source "$(dirname "$0")/common.sh"
PARALLEL=0; MODE=quick
for a in "$@"; do
  case "$a" in
    --parallel) PARALLEL=1 ;;
    --long) MODE=long ;;
    *) echo "usage: bash bench/vs_lammps.sh [--parallel] [--long]" >&2; exit 2 ;;
  esac
done
ensure_build
apt_need lammps openmpi-bin
LMP=$(command -v lmp || command -v lmp_serial || command -v lmp_mpi)
OUT="${OUT:-$BUILD/results}"
mkdir -p "$OUT"
echo "machine: $(machine_line)"
echo "partflow: $("$PARTFLOW" --version) ($BUILD)"
echo "LAMMPS: $("$LMP" -h | grep -m1 -o 'Simulator - .*' | sed 's/Simulator - //') ($LMP)"
MODE=$MODE PARALLEL=$PARALLEL PARTFLOW="$PARTFLOW" LMP="$LMP" OUT="$OUT" SIZES="${SIZES:-}" REPS="${REPS:-}" SKIN="${SKIN:-}" \
  python3 "$ROOT/bench/vs_lammps.py"
