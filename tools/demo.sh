#!/usr/bin/env bash
# The toolkit's pipeline in miniature (`./porelab demo`): a crushable-grain oedometer sweep with
# two packings (data/sweeps/demo_agglomerates.toml) -> its uniaxial_strain table -> the Ewing Bank
# forecast on that table, beside the same field on the 61-grain sample's table (its own) and on the
# closed-form table -> figures -> where everything is.  Usage: tools/demo.sh BUILD_DIR OUT_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$1"
out="$(mkdir -p "$2" && cd "$2" && pwd)"
bin="$build/bin"
python=/usr/bin/python3; [ -x "$python" ] || python=python3
start=$(date +%s)

echo "porelab demo: 1/4 oedometer sweep of crushable agglomerates (2 packings, 2 points at once)" >&2
"$bin/upscale" run "$root/data/sweeps/demo_agglomerates.toml" --out "$out/sweep" --jobs 2 --threads 1 --overwrite >/dev/null
echo "porelab demo: 2/4 Ewing Bank forecast on the sweep's table, the seed sample's table and the closed form" >&2
field="$root/data/fields/ewing_bank.toml"
"$bin/reservoir" run "$field" --set "rock.table=\"$out/sweep/tables.h5\"" --set 'rock.table_name="uniaxial_strain"' \
    --out "$out/forecast_dem" --overwrite --quiet >/dev/null
"$bin/reservoir" run "$field" --out "$out/forecast_seed_sample" --overwrite --quiet >/dev/null   # the field's own table
"$bin/reservoir" run "$field" --set 'rock.table="../tables/ewing_bank_closed_form.csv"' --set 'rock.table_name=""' \
    --out "$out/forecast_closed_form" --overwrite --quiet >/dev/null
echo "porelab demo: 3/4 figures" >&2
figures=""
if "$python" -c "import matplotlib, h5py" 2>/dev/null; then
  "$python" "$root/tools/plot/porelab_plot.py" "$out/sweep" --out "$out/figures" >/dev/null
  "$python" "$root/tools/plot/porelab_plot.py" "$out/forecast_dem" --out "$out/figures" --label "DEM table" >/dev/null
  figures="$out/figures"
else
  echo "porelab demo: python3-matplotlib or python3-h5py missing: no figures (./porelab installs them)" >&2
fi
echo "porelab demo: 4/4 summary" >&2
"$python" - "$out" "$figures" "$(( $(date +%s) - start ))" <<'PY'
import csv, json, os, sys
out, figures, seconds = sys.argv[1], sys.argv[2], sys.argv[3]
m = json.load(open(os.path.join(out, "sweep", "manifest.json")))
rows = list(csv.DictReader(l for l in open(os.path.join(out, "sweep", "uniaxial_strain.csv")) if not l.startswith("#")))
print(f"sweep             {len(m['points'])} points ({m['replicates']} packings), "
      f"{sum(p['wall_s'] for p in m['points']):.0f} s of runs: {out}/sweep/manifest.json")
print(f"table             {out}/sweep/uniaxial_strain.csv (and tables.h5): porosity, k/k0 ... against sigma'_v, mean and _std")
for s in (1e6, 10e6, 30e6, 60e6):
    r = min(rows, key=lambda r: abs(float(r["effective_stress_Pa"]) - s))
    print(f"  sigma'_v {float(r['effective_stress_Pa'])/1e6:5.1f} MPa  porosity {float(r['porosity']):.3f} +- {float(r['porosity_std']):.3f}"
          f"  k/k0 {float(r['k_over_k0']):.3g} +- {float(r['k_over_k0_std']):.2g}")
print("Ewing Bank, 30 yr  this sweep's table   61-grain table (3 packings)   closed-form table")
runs = [json.load(open(os.path.join(out, d, "summary.json"))) for d in ("forecast_dem", "forecast_seed_sample", "forecast_closed_form")]
for key, label, scale, unit in (("cumulative_m3", "cumulative", 1e6, "Mm^3"), ("final_mean_pressure_Pa", "mean pressure", 1e6, "MPa"),
                                ("final_k_over_k0_well", "k/k0 at well", 1, ""), ("final_compaction_mean_m", "compaction", 1, "m")):
    print(f"  {label:16s}" + "".join(f" {r[key]/scale:10.4g} {unit:5s}          " for r in runs))
print(f"forecasts         {out}/forecast_dem, forecast_seed_sample, forecast_closed_form (forecast.csv, profiles.csv, summary.json)")
if figures:
    print(f"figures           {figures}/table_uniaxial_strain.svg, forecast_series.svg, forecast_profiles.svg (and .png)")
print(f"wall time         {seconds} s")
PY
