#!/usr/bin/env bash
# Bounded fuzzing of porelab's input readers (tests/fuzz): configures and builds the libFuzzer
# targets with clang (PORELAB_FUZZ=ON: ASan + UBSan + coverage) in build-fuzz/, then runs each
# target for SECONDS (default 60).  Usage: tools/fuzz.sh [SECONDS] [TARGET ...]
# Seeds come from tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/ (read only);
# the growing corpus, the logs and every crash, hang or out-of-memory input go to a scratch
# folder outside the repository (PORELAB_FUZZ_SCRATCH, default a fresh mktemp -d), printed at
# the end.  Exit status 1 when any target found something.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
build="${PORELAB_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="$(nproc 2>/dev/null || echo 2)"
all_targets=(fuzz_scene fuzz_field fuzz_particle_file fuzz_table_csv fuzz_table_h5 fuzz_rocktab)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev libomp-dev)" >&2
  exit 2
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DPORELAB_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >&2
fi
cmake --build "$build" -j "$jobs" --target porelab_fuzz_targets >&2

scratch="${PORELAB_FUZZ_SCRATCH:-$(mktemp -d "${TMPDIR:-/tmp}/porelab_fuzz.XXXXXX")}"
mkdir -p "$scratch"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
# A request beyond the allocator's limit returns null as glibc's malloc would (libhdf5 then reports
# "memory allocation failed"), instead of ASan aborting; full stacks through libhdf5 for leaks.
export ASAN_OPTIONS="${ASAN_OPTIONS:-allocator_may_return_null=1:fast_unwind_on_malloc=0}"
# libhdf5 1.10 leaks on the error paths of damaged files (inside the library): not findings
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/sanitizer/lsan.supp}"
status=0
summary=()
for t in "${targets[@]}"; do
  work="$scratch/$t"
  mkdir -p "$work/corpus" "$work/artifacts"
  seeds=("$root/tests/fuzz/corpus/$t")
  [ -d "$root/tests/fuzz/regressions/$t" ] && seeds+=("$root/tests/fuzz/regressions/$t")
  echo "fuzz.sh: $t for ${seconds} s (log $work/log)" >&2
  rc=0
  # The first folder receives the new inputs; the committed seeds are only read.  Fork mode (one
  # child at a time) goes on after a finding, so that one slow scene or one crash does not end
  # the run: every crash, timeout and out-of-memory input is saved under artifacts/.
  "$build/bin/$t" "$work/corpus" "${seeds[@]}" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$work/artifacts/" \
      > "$work/log" 2>&1 || rc=$?
  last="$(grep -E '^#[0-9]+: cov:' "$work/log" | tail -1 || true)"
  field() { sed -n "s/.*$1 \([0-9]*\).*/\1/p" <<<"$last"; }
  execs="$(sed -n 's/^#\([0-9]*\):.*/\1/p' <<<"$last")"
  found="$(find "$work/artifacts" -type f | wc -l)"
  line="$t: ${execs:-?} runs in $(field ' time:') s ($(field 'exec\/s') exec/s), cov $(field 'cov:'), ft $(field 'ft:'), corpus $(field 'corp:'), $found finding(s)"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    status=1
    line="$line (exit $rc): $(cd "$work/artifacts" && ls | sed 's/-.*//' | sort | uniq -c | tr -s ' \n' ' ')"
  fi
  summary+=("$line")
done
echo "fuzz.sh: results (scratch $scratch)"
printf '  %s\n' "${summary[@]}"
exit $status
