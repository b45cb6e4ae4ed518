#!/bin/bash
# Include layering of the source tree (or of the tree given as $1): every #include "folder/file.h" between folders must point
# down the order below (a folder may use the folders before it, never one after it), so no folder
# includes one above it and no two folders include each other.  Prints each upward edge and exits 1
# if there is one.  Run by ctest (test "Layers.IncludesPointDown").
#
# porescale, bottom to top:
#   core     the state: particles, materials, types, neighbour list, groups, load balance
#   wall     walls, their contact batch and the servo law
#   contact  contact laws and their registry
#   bond     the bonded-particle model, cement and dissolution, fragments
#   engine   the Simulation (Verlet + forces + checks) and its thread schedule
#   pack     packings, particle files, agglomerate layouts
#   io       run files, checkpoints, reports
#   lab      lab tests (cells, stages, analysis)
#   scene    scene reading (builds an engine, a packing, bonds, groups, a lab test from TOML)
#   run      the runner (scene -> outputs)
#   verify   verification experiments
#   app      the porescale command
# Libraries: common (porelab/) under everything; reservoir and upscale use no porescale folder;
# upscale and calibrate may use porescale's entry points (scene/, run/) only.
set -u
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}  # a tree to check (default: this one)
order=(core wall contact bond engine pack io lab scene run verify app)
declare -A rank
for i in "${!order[@]}"; do rank[${order[$i]}]=$i; done
bad=0
report() { echo "upward include: $1 -> $2"; bad=1; }
while IFS= read -r -d '' f; do
  rel=${f#"$root/"}
  lib=${rel%%/*}
  sub=${rel#*/}; sub=${sub%%/*}
  while IFS= read -r inc; do
    top=${inc%%/*}
    [ "$top" = "$inc" ] && continue          # same folder
    [ "$top" = porelab ] && continue         # common, under everything
    [ -z "${rank[$top]+x}" ] && continue     # not a porescale folder (system or library header)
    case $lib in
      porescale)
        [ -z "${rank[$sub]+x}" ] && { echo "porescale folder '$sub' is not in the layer order ($rel)"; bad=1; continue; }
        (( ${rank[$top]} > ${rank[$sub]} )) && report "$rel" "$inc" ;;
      upscale|calibrate)
        [ "$top" = scene ] || [ "$top" = run ] || report "$rel" "$inc (only scene/ and run/ are porescale's entry points)" ;;
      reservoir|common)
        report "$rel" "$inc (no porescale folder here)" ;;
    esac
  done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f")
done < <(for d in porescale upscale calibrate reservoir common; do [ -d "$root/$d" ] && echo "$root/$d"; done | xargs -d '\n' -I{} find {} \( -name '*.h' -o -name '*.cpp' \) -print0)
if [ $bad = 0 ]; then echo "include layering: every edge points down (${order[*]})"; fi
exit $bad
