#!/usr/bin/env bash
# YADE 2023.02 peer benchmark B (bonded sample, CohFrictMat bonds with moments), from this repo.
#
# Usage: run_yade_bonded.sh [CORES] [NSTEPS]
#   CORES   YADE threads (yade -jN)                                   (default 1)
#   NSTEPS  steps of the unconfined compression between plates         (default 3000)
# Deck: yade_bonded.py (9,232 spheres of packing_settled_yade.txt bonded where closer than
# 1.05 (R1+R2), top plate at 0.02 m/s).  Prints one line:
#   yade phase=bonded cores=N steps=S wall_s=... particle_steps_per_s=... bonds=...
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
CORES="${1:-1}"
NSTEPS="${2:-3000}"
for v in CORES NSTEPS; do
  [[ "${!v}" =~ ^[1-9][0-9]*$ ]] || { echo "run_yade_bonded.sh: error: $v must be a positive integer (got '${!v}')" >&2; exit 1; }
done
command -v yade >/dev/null 2>&1 || { echo "run_yade_bonded.sh: error: 'yade' not found in PATH (Debian 12: apt-get install -y yade)" >&2; exit 1; }
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp "$HERE/yade_bonded.py" "$HERE/packing_settled_yade.txt" "$WORK/"
cd "$WORK"
out="$(NSTEPS="$NSTEPS" yade -j"$CORES" -n -x yade_bonded.py 2>&1)" || { echo "$out" >&2; exit 1; }
line="$(grep '^BENCH_RESULT' <<<"$out" | tail -1)"
[ -n "$line" ] || { echo "$out" >&2; echo "run_yade_bonded.sh: error: no BENCH_RESULT line" >&2; exit 1; }
get() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$line"; }
echo "yade phase=bonded cores=$CORES steps=$(get steps) wall_s=$(get wall_s) particle_steps_per_s=$(get pstep_per_s) bonds=$(get bonds_initial)"
