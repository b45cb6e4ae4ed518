#!/usr/bin/python3
"""OPM Flow against `reservoir run` on the same table, grid, fluid and well (docs/validation.md).

  validate_opm_rocktab.py --reservoir BIN --upscale BIN --field FIELD.toml --deck DECK.DATA --work DIR

1. `reservoir run FIELD` (its summary gives the initial porosity and permeability and the stresses);
2. `upscale export` of the field's [rock] table as DIR/ROCKTAB.INC (multipliers 1 at the initial
   effective stress, pressure p = (sigma_v - sigma'_v) / alpha in barsa);
3. checks that the deck's PORO, PERMX and connection factor are the field's (PORO, PERM in mD, and
   CF = k A / (dx/2) in cP rm3/day/bar for the field's x = 0 face well), so the twin cannot drift;
4. `flow DECK` in DIR, its summary read with OPM's `summary` tool;
5. cumulative production at 1, 2, 5 and 10 years and at the end: OPM within 2% of the field.
Writes DIR/comparison.csv.  Exit 0 pass, 1 fail, 77 OPM Flow not installed (ctest: skipped).
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib

MD = 9.869233e-16            # m^2 per millidarcy
CF_METRIC = 86400 * 1e5 / 1e-3  # m^3 (k A / L) -> cP rm3/day/bar
TOLERANCE = 0.02
YEAR = 365.25 * 86400


def fail(msg):
    print(f"validate_opm_rocktab: FAIL: {msg}")
    sys.exit(1)


def run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r.stdout


def deck_value(deck, keyword):
    """The first value after KEYWORD ('N*value' or 'value'), or of the COMPDAT CF item."""
    m = re.search(rf"^{keyword}\s*\n(?:--.*\n)*\s*(?:\d+\*)?([0-9.eE+-]+)", deck, re.M)
    if not m:
        fail(f"the deck has no {keyword} value")
    return float(m.group(1))


def main():
    a = argparse.ArgumentParser()
    for k in ("reservoir", "upscale", "field", "deck", "work"):
        a.add_argument("--" + k, required=True)
    args = a.parse_args()
    if not shutil.which("flow") or not shutil.which("summary"):
        print("validate_opm_rocktab: SKIP: OPM Flow is not installed (`./porelab validate` installs libopm-simulators-bin)")
        sys.exit(77)
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    # 1. the field
    run([args.reservoir, "run", args.field, "--out", os.path.join(work, "field"), "--quiet"])
    summary = json.load(open(os.path.join(work, "field", "summary.json")))
    forecast = list(csv.DictReader(open(os.path.join(work, "field", "forecast.csv"))))
    with open(args.field, "rb") as f:
        field = tomllib.load(f)
    grid = field["grid"]
    if grid["geometry"] != "linear":
        fail("the twin deck is a linear grid")

    # 2. the ROCKTAB include from the field's table
    table = os.path.join(os.path.dirname(os.path.abspath(args.field)), field["rock"]["table"])
    export = [args.upscale, "export", table, "--rocktab", os.path.join(work, "ROCKTAB.INC"),
              "--overburden", f"{summary['vertical_stress_Pa']!r} Pa", "--biot", str(field["rock"].get("biot", 1.0)),
              "--initial-effective-stress", f"{summary['initial_effective_stress_Pa']!r} Pa"]
    if "table_name" in field["rock"]:
        export += ["--table", field["rock"]["table_name"]]
    run(export)

    # 3. the deck's numbers are the field's
    deck = open(args.deck).read()
    n = summary["cells"]
    def metres(key):
        v = grid[key]
        if isinstance(v, str):
            number, _, unit = v.partition(" ")
            if unit != "m":
                fail(f"{args.field}: [grid] {key} = {v!r}: this check reads lengths in m")
            return float(number)
        return float(v)
    length, width, thick = metres("length"), metres("width"), metres("thickness")
    k = summary["initial_permeability_m2"]
    cf = k * width * thick / (length / n / 2) * CF_METRIC
    comp = re.search(r"^COMPDAT\s*\n(?:--.*\n)*\s*'P'\s+\S+\s+\S+\s+\S+\s+\S+\s+\S+\s+\S+\s+([0-9.eE+-]+)", deck, re.M)
    if not comp:
        fail("the deck's COMPDAT has no connection factor (item 8)")
    for name, deck_v, field_v in (("PORO", deck_value(deck, "PORO"), summary["initial_porosity_1"]),
                                  ("PERMX (mD)", deck_value(deck, "PERMX"), k / MD),
                                  ("COMPDAT CF (cP rm3/day/bar)", float(comp.group(1)), cf)):
        if abs(deck_v / field_v - 1) > 1e-6:
            fail(f"{args.deck}: {name} = {deck_v!r}, the field gives {field_v!r} (the table changed? write the field's value into the deck)")

    # 4. OPM Flow
    case = os.path.splitext(os.path.basename(args.deck))[0]
    shutil.copy(args.deck, work)
    run(["flow", case + ".DATA", "--output-dir=opm"], cwd=work)
    out = run(["summary", "-r", os.path.join(work, "opm", case), "TIME", "FOPT", "FOPR", "WBHP:P"])
    opm = []
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and not f[0].isalpha():
            opm.append([float(x) for x in f])
    if not opm:
        fail("no summary rows from OPM Flow")

    # 5. cumulative production
    rows = []
    worst = 0.0
    for r in forecast[1:]:
        t_d = float(r["time_s"]) / 86400
        o = min(opm, key=lambda x: abs(x[0] - t_d))
        if abs(o[0] - t_d) > 1e-3:
            fail(f"OPM has no report step at {t_d} days")
        cum = float(r["cumulative_m3"])
        rel = o[1] / cum - 1 if cum > 0 else 0.0
        rows.append((t_d / 365.25, cum, o[1], rel, float(r["rate_m3_per_s"]) * 86400, o[2], float(r["bhp_Pa"]) / 1e5, o[3]))
    with open(os.path.join(work, "comparison.csv"), "w") as f:
        f.write("time_yr,field_cumulative_m3,opm_cumulative_m3,relative_difference_1,field_rate_m3_per_day,opm_rate_m3_per_day,"
                "field_bhp_bar,opm_bhp_bar\n")
        for row in rows:
            f.write(",".join(f"{x!r}" for x in row) + "\n")
    print(f"{'t (yr)':>7} {'field cum (m3)':>15} {'OPM cum (m3)':>13} {'diff':>7} {'rate field/OPM (m3/d)':>22} {'BHP field/OPM (bar)':>20}")
    for row in rows:
        if any(abs(row[0] - y) < 1e-6 for y in (1, 2, 5, 10)) or row is rows[-1]:
            worst = max(worst, abs(row[3]))
            print(f"{row[0]:7.2f} {row[1]:15.1f} {row[2]:13.1f} {100 * row[3]:6.2f}% {row[4]:10.2f} / {row[5]:9.2f} {row[6]:9.1f} / {row[7]:8.1f}")
    print(f"largest cumulative difference {100 * worst:.2f}% (tolerance {100 * TOLERANCE:.0f}%); {work}/comparison.csv")
    if worst > TOLERANCE:
        fail(f"OPM's cumulative production differs by {100 * worst:.2f}% (> {100 * TOLERANCE:.0f}%)")
    print("validate_opm_rocktab: PASS")


if __name__ == "__main__":
    main()
