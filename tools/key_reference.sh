#!/usr/bin/env bash
# The key references, recorded from the readers (porescale keys, reservoir keys) while they read
# every scene and field of data/ and three small example scenes of the test corpus:
#   tools/key_reference.sh BUILD_DIR OUT_DIR   writes OUT_DIR/scene-keys.md and OUT_DIR/field-keys.md
#   tools/key_reference.sh BUILD_DIR --check [DOCS_DIR]
#                                              regenerates them in a scratch folder and fails (exit 1,
#                                              with the diff) when DOCS_DIR (docs/) differs: it is stale
# ./porelab keys runs the first form into docs/.
set -euo pipefail
export LC_ALL=C
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:?usage: tools/key_reference.sh BUILD_DIR OUT_DIR|--check}"
target="${2:?usage: tools/key_reference.sh BUILD_DIR OUT_DIR|--check}"
cd "$root"
scenes=(data/scenes/*.toml data/bench/*.toml tests/fuzz/corpus/fuzz_scene/demo.toml
        tests/fuzz/corpus/fuzz_scene/lattice27.toml tests/fuzz/corpus/fuzz_scene/random_box.toml)
fields=(data/fields/*.toml)
docs="${3:-$root/docs}"
out="$target"
if [ "$target" = "--check" ]; then
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"
OMP_NUM_THREADS=1 "$build/bin/porescale" keys "${scenes[@]}" --out "$out/scene-keys.md"
"$build/bin/reservoir" keys "${fields[@]}" --out "$out/field-keys.md"
if [ "$target" = "--check" ]; then
  rc=0
  for page in scene-keys.md field-keys.md; do
    if ! diff -u "$docs/$page" "$out/$page"; then
      echo "$docs/$page differs from what the readers accept now: run ./porelab keys" >&2
      rc=1
    fi
  done
  exit $rc
fi
echo "wrote $out/scene-keys.md and $out/field-keys.md"
