#!/usr/bin/env bash
# LIGGGHTS 3.8 peer benchmark (Benchmark A, 10,000 spheres, Hertz-Mindlin), reproducible from this repo.
#
# Usage: run_liggghts.sh [OUTDIR] [CORES] [NSTEPS]
#   OUTDIR  where data files and logs go (default: a fresh mktemp -d dir)
#   CORES   MPI ranks: 1 = plain `liggghts`, N>1 = `mpirun --allow-run-as-root -np N liggghts`
#           with `processors N 1 1` (split along x, so the settling pile stays balanced).
#           Tested with 1 and 2.                                               (default 1)
#   NSTEPS  settling steps (default 20000; env NSTEPS also works)
#   env DENSE_STEPS  steps of the dense phase (default 5000)
#
# Phases: (a) lattice10k.txt -> LIGGGHTS data file (type 1, density 2650, diameter 2r),
#         (b) settle NSTEPS steps from the lattice, write_data settled.data,
#         (c) dense phase DENSE_STEPS steps restarting (read_data) from settled.data
#             (positions and velocities; tangential contact history is not carried over),
#         (d) one result line per phase:
#   liggghts phase=settle cores=1 steps=20000 loop_s=... particle_steps_per_s=... contacts_per_particle=...
# particle_steps_per_s = atoms*steps/loop_s with loop_s = LIGGGHTS "Loop time" of the main run
# (the 1-step timestep-check run is excluded); contacts_per_particle = v_zavg at the last step.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
DECK="$HERE/in.liggghts_packing"
LATTICE="$HERE/lattice10k.txt"

OUTDIR="${1:-}"
CORES="${2:-1}"
NSTEPS="${3:-${NSTEPS:-20000}}"
DENSE_STEPS="${DENSE_STEPS:-5000}"

die() { echo "run_liggghts.sh: error: $*" >&2; exit 1; }

for v in CORES NSTEPS DENSE_STEPS; do
  [[ "${!v}" =~ ^[1-9][0-9]*$ ]] || die "$v must be a positive integer (got '${!v}')"
done
command -v liggghts >/dev/null 2>&1 || die "'liggghts' not found in PATH. Install LIGGGHTS 3.8 (Debian 12: apt-get install -y liggghts)."
if (( CORES > 1 )); then
  command -v mpirun >/dev/null 2>&1 || die "'mpirun' not found; needed for CORES=$CORES (Debian: apt-get install -y openmpi-bin), or use CORES=1."
fi
[[ -r "$DECK" ]]    || die "deck not found: $DECK"
[[ -r "$LATTICE" ]] || die "lattice not found: $LATTICE"

if [[ -z "$OUTDIR" ]]; then OUTDIR="$(mktemp -d -t liggghts_bench.XXXXXX)"; fi
mkdir -p "$OUTDIR"
OUTDIR="$(cd "$OUTDIR" && pwd)"
echo "# run_liggghts.sh: outdir=$OUTDIR cores=$CORES settle_steps=$NSTEPS dense_steps=$DENSE_STEPS" >&2

# (a) lattice10k.txt ('#' comment lines, then x y z r in m) -> LIGGGHTS read_data file,
#     same layout as a LAMMPS data file. Box from a '# ... box LX LY LZ' header, else 0.044 0.044 0.08.
awk '
  BEGIN { lx = 0.044; ly = 0.044; lz = 0.08; n = 0 }
  /^[[:space:]]*#/ { for (i = 1; i < NF; i++) if ($i == "box" && i + 3 <= NF) { lx = $(i+1); ly = $(i+2); lz = $(i+3) } ; next }
  NF == 0 { next }
  NF < 4  { printf("bad line %d: %s\n", NR, $0) > "/dev/stderr"; exit 2 }
  { n++; x[n] = $1; y[n] = $2; z[n] = $3; r[n] = $4 }
  END {
    if (n == 0) { print "no particles read" > "/dev/stderr"; exit 2 }
    printf("LIGGGHTS data file: jittered lattice, %d spheres\n\n", n)
    printf("%d atoms\n1 atom types\n\n", n)
    printf("%.9e %.9e xlo xhi\n%.9e %.9e ylo yhi\n%.9e %.9e zlo zhi\n\n", 0, lx, 0, ly, 0, lz)
    printf("Atoms\n\n")
    for (i = 1; i <= n; i++) printf("%d 1 %.9e %.1f %.9e %.9e %.9e\n", i, 2 * r[i], 2650.0, x[i], y[i], z[i])
  }' "$LATTICE" > "$OUTDIR/lattice.data"

cp "$DECK" "$OUTDIR/in.liggghts_packing"

if (( CORES == 1 )); then
  LAUNCH=(liggghts)
else
  LAUNCH=(mpirun --allow-run-as-root -np "$CORES" liggghts)
fi
export OMP_NUM_THREADS=1

# run_phase NAME DATAFILE STEPS OUTDATA
run_phase() {
  local name=$1 datafile=$2 steps=$3 outdata=$4 log="$OUTDIR/log.$1"
  echo "# phase $name: (cd $OUTDIR && ${LAUNCH[*]} -in in.liggghts_packing -var datafile $datafile -var nsteps $steps -var outdata $outdata -var px $CORES -log log.$name)" >&2
  if ! (cd "$OUTDIR" && "${LAUNCH[@]}" -in in.liggghts_packing -var datafile "$datafile" -var nsteps "$steps" \
          -var outdata "$outdata" -var px "$CORES" -var py 1 -var pz 1 -log "log.$name" -screen none); then
    tail -n 20 "$log" >&2 2>/dev/null || true
    die "LIGGGHTS failed in phase $name (log: $log)"
  fi
  grep -q '^ERROR' "$log" && { grep '^ERROR' "$log" >&2; die "LIGGGHTS reported an error in phase $name (log: $log)"; }
  [[ -s "$OUTDIR/$outdata" ]] || die "phase $name did not write $outdata"
  # main run = last "Loop time" line; contacts = v_zavg (5th thermo column) of the thermo row just before it
  awk -v name="$name" -v cores="$CORES" -v steps="$steps" '
    $1 ~ /^[0-9]+$/ && NF == 6 { last = $5 }
    /^Loop time of/ { loop = $4; zavg = last
                      for (i = 1; i <= NF; i++) if ($i == "with") atoms = $(i+1) }
    END {
      if (loop == "" || loop <= 0) { print "no Loop time found" > "/dev/stderr"; exit 2 }
      printf("liggghts phase=%s cores=%s steps=%d loop_s=%.3f particle_steps_per_s=%.4g contacts_per_particle=%.4f\n",
             name, cores, steps, loop, atoms * steps / loop, zavg)
    }' "$log"
}

run_phase settle lattice.data "$NSTEPS"      settled.data
run_phase dense  settled.data "$DENSE_STEPS" dense_final.data
