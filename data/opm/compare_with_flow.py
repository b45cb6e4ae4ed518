#!/usr/bin/python3
"""OPM Flow against `reservoir run` on the same rock, grid, fluid and well (docs/validation.md).

  compare_with_flow.py --reservoir BIN --upscale BIN --field FIELD.toml --deck DECK.DATA --work DIR [--bhp MPA] [--fine]

A producer (the field's rate > 0, the deck's WCONPROD) or an injector (rate < 0, WCONINJE of
WATER or OIL): the well's sign is read from the field and must be the deck's.
1. `reservoir run FIELD` (its summary gives the initial porosity and permeability and the stresses);
2. a field with a [rock] table: `upscale export` of it as DIR/ROCKTAB.INC (multipliers 1 at the
   initial effective stress, pressure p = (sigma_v - sigma'_v) / alpha in barsa); a closed-form
   rock must be OPM's ROCK form (pore_volume = "opm", stress_sensitivity 0), checked in 3.;
3. checks that the deck's PORO, PERMX and well are the field's (PORO, PERM in mD; a Peaceman well:
   CF left to Flow and the diameter 2 r_w; a face well: CF = k A / (dx/2) in cP rm3/day/bar; the
   rate in sm3/d and the pressure limit in bar; for a closed-form rock ROCK's reference pressure,
   the initial pressure, and compressibility, alpha c_phi in 1/bar), so the twin cannot drift;
4. `flow DECK` in DIR, its summary read with OPM's `summary` tool;
5. cumulative production (or injection) at 1 month, 1, 2, 5 and 10 years and at the end: OPM
   within 2% of the field; with --bhp both wells on BHP control and the rates within 3% too; with
   --fine OPM also at <= 0.25-day steps (TUNING, --enable-tuning), which is then the reference,
   and its own time-step error (its own steps against those) printed beside.
Writes DIR/comparison.csv (an injection's volumes and rates positive, as Flow's FWIT/FWIR).
Exit 0 pass, 1 fail, 77 OPM Flow not installed (ctest: skipped).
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
TOLERANCE = 0.02       # cumulative production
RATE_TOLERANCE = 0.03  # rates, on BHP control
YEAR = 365.25 * 86400


def fail(msg):
    print(f"compare_with_flow: FAIL: {msg}")
    sys.exit(1)


def run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r.stdout


def metres_of(v):
    """A field length: a number (m) or a string "<number> m"."""
    if isinstance(v, str):
        number, _, unit = v.partition(" ")
        if unit != "m":
            fail(f"length {v!r}: this check reads lengths in m")
        return float(number)
    return float(v)


# the field units these checks read, in the deck's METRIC units (bar, sm3/d, 1/bar)
DECK_UNITS = {"MPa": 10.0, "bar": 1.0, "Pa": 1e-5, "m^3/d": 1.0, "1/Pa": 1e5, "1/bar": 1.0, "cP": 1.0}


def deck_units_of(v, what):
    """A field quantity "<number> <unit>" (or a bare number, 0 only) in the deck's units."""
    if not isinstance(v, str):
        if float(v) == 0:
            return 0.0
        fail(f"{what} {v!r}: give it with a unit")
    number, _, unit = v.partition(" ")
    if unit not in DECK_UNITS:
        fail(f"{what} {v!r}: this check reads {', '.join(DECK_UNITS)}")
    return float(number) * DECK_UNITS[unit]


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
    a.add_argument("--bhp", help="BHP control at this pressure (MPa) in both, instead of the files' rate control")
    a.add_argument("--fine", action="store_true", help="also run OPM at <= 0.25-day steps (TUNING) and report its time-step error")
    args = a.parse_args()
    if not shutil.which("flow") or not shutil.which("summary"):
        print("compare_with_flow: SKIP: OPM Flow is not installed (`./porelab validate` installs libopm-simulators-bin)")
        sys.exit(77)
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    # 1. the field
    with open(args.field, "rb") as f:
        field = tomllib.load(f)
    well = field["well"]
    if "period" in well or well.get("control") != "rate":
        fail("the twin decks hold one rate period: [well] control = \"rate\" and no [[well.period]]")
    field_rate = deck_units_of(well["rate"], "[well] rate")  # sm3/d, < 0 injects
    inject = field_rate < 0
    if args.bhp:  # the same well on BHP control: the field's [well] rate keys replaced
        text = open(args.field).read()
        text = re.sub(r'^control = "rate"\n', f'control = "bhp"\nbhp = "{float(args.bhp)!r} MPa"\n', text, flags=re.M)
        text = re.sub(r'^(rate|bhp_limit|bhp_max) = .*\n', "", text, flags=re.M)
        table_line = re.search(r'^table = "(.*)"', text, re.M)
        if table_line:
            text = text.replace(table_line.group(0), f'table = "{os.path.join(os.path.dirname(os.path.abspath(args.field)), table_line.group(1))}"')
        bhp_field = os.path.join(work, "field_bhp.toml")
        open(bhp_field, "w").write(text)
    field_path = os.path.join(work, "field_bhp.toml") if args.bhp else args.field
    run([args.reservoir, "run", field_path, "--out", os.path.join(work, "field"), "--quiet"])
    summary = json.load(open(os.path.join(work, "field", "summary.json")))
    forecast = list(csv.DictReader(open(os.path.join(work, "field", "forecast.csv"))))
    grid = field["grid"]
    if grid["geometry"] != "linear":
        fail("the twin deck is a linear grid")

    # 2. the ROCKTAB include from the field's table (a closed-form rock is the deck's ROCK, checked below)
    rock = field["rock"]
    deck = open(args.deck).read()
    if rock.get("unloading", "reversible") != "reversible":
        fail("Flow's ROCK and ROCKCOMP REVERS unload along the loading law: the twin needs [rock] unloading = \"reversible\" (or none)")
    has_rocktab = re.search(r"^INCLUDE\s*\n(?:--.*\n)*\s*'ROCKTAB.INC'", deck, re.M) is not None
    if "table" in rock:
        if not has_rocktab:
            fail(f"{args.deck}: a field with a [rock] table needs the deck to INCLUDE 'ROCKTAB.INC'")
        table = os.path.join(os.path.dirname(os.path.abspath(args.field)), rock["table"])
        export = [args.upscale, "export", table, "--rocktab", os.path.join(work, "ROCKTAB.INC"),
                  "--overburden", f"{summary['vertical_stress_Pa']!r} Pa", "--biot", str(rock.get("biot", 1.0)),
                  "--initial-effective-stress", f"{summary['initial_effective_stress_Pa']!r} Pa"]
        if "table_name" in rock:
            export += ["--table", rock["table_name"]]
        run(export)
    elif "rocktab" in rock:
        fail("a field on a ROCKTAB file has no twin deck here (give the [rock] table it was exported from)")
    else:
        if has_rocktab or re.search(r"^ROCKTAB", deck, re.M):
            fail(f"{args.deck}: a closed-form rock's twin has ROCK, not ROCKTAB")
        if rock.get("pore_volume", "linear") != "opm":
            fail("a closed-form rock's twin needs [rock] pore_volume = \"opm\" (OPM's ROCK: 1 + X + X^2/2)")
        if deck_units_of(rock.get("stress_sensitivity", 0), "[rock] stress_sensitivity") != 0:
            fail("ROCK changes no permeability: the twin needs [rock] stress_sensitivity = 0")

    # 3. the deck's numbers are the field's
    n = summary["cells"]
    length, width, thick = (metres_of(grid[key]) for key in ("length", "width", "thickness"))
    k = summary["initial_permeability_m2"]
    spec = re.search(r"^WELSPECS\s*\n(?:--.*\n)*\s*'([^']+)'", deck, re.M)
    if not spec:
        fail("the deck's WELSPECS names no well")
    well_name = spec.group(1)
    comp = re.search(rf"^COMPDAT\s*\n(?:--.*\n)*\s*'{well_name}'(?:\s+\S+){{6}}\s+(\S+)\s+(\S+)", deck, re.M)
    if not comp:
        fail("the deck's COMPDAT has no connection factor and diameter (items 8, 9)")
    if inject:  # WCONINJE: name type status 'RATE' rate RESV BHP
        control = re.search(rf"^WCONINJE\s*\n(?:--.*\n)*(\s*'{well_name}'\s+'(WATER|OIL)'\s+'OPEN'\s+'RATE'\s+(\S+)\s+1\*\s+(\S+)\s*/)$", deck, re.M)
        if not control or "WCONPROD" in deck:
            fail(f"{args.deck}: an injecting field's twin has one WCONINJE line (WATER or OIL, 'RATE' rate 1* BHP) and no WCONPROD")
        limit_key = "bhp_max"
    else:  # WCONPROD: name status 'ORAT' ORAT 4* BHP
        control = re.search(rf"^WCONPROD\s*\n(?:--.*\n)*(\s*'{well_name}'\s+'OPEN'\s+()'ORAT'\s+(\S+)\s+4\*\s+(\S+)\s*/)$", deck, re.M)
        if not control or "WCONINJE" in deck:
            fail(f"{args.deck}: a producing field's twin has one WCONPROD line ('ORAT' rate 4* BHP) and no WCONINJE")
        limit_key = "bhp_limit"
    phase = {"WATER": "W", "OIL": "O", "": "O"}[control.group(2)]
    checks = [("PORO", deck_value(deck, "PORO"), summary["initial_porosity_1"]), ("PERMX (mD)", deck_value(deck, "PERMX"), k / MD),
              ("well rate (sm3/d)", float(control.group(3)), abs(field_rate)),
              ("well BHP limit (bar)", float(control.group(4)), deck_units_of(well[limit_key], f"[well] {limit_key}"))]
    # the flowing phase's PVT (PVTW for water, PVCDO for the dead oil): reference pressure the
    # initial one, Bw or Bo 1 there, the field's compressibility and viscosity, viscosibility 0
    pvt_key = "PVTW" if phase == "W" else "PVCDO"
    pvt = re.search(rf"^{pvt_key}\s*\n(?:--.*\n)*\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*/", deck, re.M)
    if not pvt:
        fail(f"{args.deck}: the flowing phase has no {pvt_key} (pref B c mu viscosibility)")
    if float(pvt.group(2)) != 1 or float(pvt.group(5)) != 0:
        fail(f"{args.deck}: {pvt_key} needs B = 1 at its reference pressure and viscosibility 0 (the field's density is given at p_i, its viscosity constant)")
    p_i_bar = deck_units_of(field["initial"]["pressure"], "[initial] pressure")
    checks += [(f"{pvt_key} reference pressure (bar)", float(pvt.group(1)), p_i_bar),
               (f"{pvt_key} compressibility (1/bar)", float(pvt.group(3)), deck_units_of(field["fluid"]["compressibility"], "[fluid] compressibility")),
               (f"{pvt_key} viscosity (cP)", float(pvt.group(4)), deck_units_of(field["fluid"]["viscosity"], "[fluid] viscosity"))]
    if "table" not in rock:
        biot = float(rock.get("biot", 1.0))
        rock_line = re.search(r"^ROCK\s*\n(?:--.*\n)*\s*(\S+)\s+(\S+)", deck, re.M)
        if not rock_line:
            fail(f"{args.deck}: a closed-form rock's twin has ROCK (reference pressure, compressibility)")
        checks += [("ROCK reference pressure (bar)", float(rock_line.group(1)), p_i_bar),
                   ("ROCK compressibility (1/bar)", float(rock_line.group(2)),
                    biot * deck_units_of(rock["pore_compressibility"], "[rock] pore_compressibility"))]
    if well.get("model", "peaceman") == "face":
        checks.append(("COMPDAT CF (cP rm3/day/bar)", float(comp.group(1)), k * width * thick / (length / n / 2) * CF_METRIC))
    else:  # Peaceman: Flow computes the factor from the diameter
        if comp.group(1) != "1*":
            fail("a Peaceman field's twin deck leaves COMPDAT's CF to Flow (1*)")
        checks.append(("COMPDAT diameter (m)", float(comp.group(2)), 2 * metres_of(well["radius"])))
    for name, deck_v, field_v in checks:
        if abs(deck_v / field_v - 1) > 1e-6:
            fail(f"{args.deck}: {name} = {deck_v!r}, the field gives {field_v!r} (the table changed? write the field's value into the deck)")

    # 4. OPM Flow (and at <= 0.25-day steps for its own time-step error)
    case = os.path.splitext(os.path.basename(args.deck))[0]
    deck_text = deck
    if args.bhp:
        if inject:  # WCONINJE: name type status 'BHP' rate (none) RESV (none) BHP
            line = f" '{well_name}' '{control.group(2)}' 'OPEN' 'BHP' 2* {10 * float(args.bhp)!r} /"
        else:
            line = f" '{well_name}' 'OPEN' 'BHP' 5* {10 * float(args.bhp)!r} /"
        deck_text = deck_text.replace(control.group(1), line, 1)
    # Flow's totals: production FOPT/FOPR, injection F?IT/F?IR of the injected phase (both > 0)
    vectors = ["TIME", f"F{phase}IT" if inject else "FOPT", f"F{phase}IR" if inject else "FOPR", f"WBHP:{well_name}"]
    for v in vectors[1:3]:
        if not re.search(rf"^{v}\s*$", deck, re.M):
            fail(f"{args.deck}: its SUMMARY section has no {v}")

    def flow(text, name, *options):
        open(os.path.join(work, name + ".DATA"), "w").write(text)
        run(["flow", name + ".DATA", "--output-dir=" + name, *options], cwd=work)
        out = run(["summary", "-r", os.path.join(work, name, name), *vectors])
        rows = [[float(x) for x in line.split()] for line in out.splitlines() if len(line.split()) == 4 and not line.split()[0].isalpha()]
        if not rows:
            fail(f"no summary rows from OPM Flow ({name})")
        return rows

    opm = flow(deck_text, case)
    fine = None
    if args.fine:
        # TUNING: first step 0.01 day, at most 0.25 day
        fine = flow(deck_text.replace("SCHEDULE\n", "SCHEDULE\nTUNING\n 0.01 0.25 /\n/\n/\n", 1), case + "_FINE", "--enable-tuning=true")

    # 5. cumulative production or injection (and rates with --bhp) at 1 month, 1, 2, 5 and 10 years
    def at(rows, t_d):
        o = min(rows, key=lambda x: abs(x[0] - t_d))
        if abs(o[0] - t_d) > 1e-3:
            fail(f"OPM has no report step at {t_d} days")
        return o

    # the reference: OPM at <= 0.25-day steps where it ran, else at its own steps
    ref = fine if fine else opm
    rows = []
    sign = -1.0 if inject else 1.0  # the field's injection is < 0, Flow's F?IT and F?IR > 0
    for r in forecast[1:]:
        t_d = float(r["time_s"]) / 86400
        o, f_ = at(ref, t_d), at(opm, t_d)
        rows.append((t_d / 365.25, sign * float(r["cumulative_m3"]), o[1], f_[1], sign * float(r["rate_m3_per_s"]) * 86400, o[2], f_[2],
                     float(r["bhp_Pa"]) / 1e5, o[3]))
    with open(os.path.join(work, "comparison.csv"), "w") as f:
        f.write(f"time_yr,field_cumulative_m3,opm_cumulative_m3{'_fine_steps' if fine else ''},opm_own_steps_cumulative_m3,field_rate_m3_per_day,"
                f"opm_rate_m3_per_day{'_fine_steps' if fine else ''},opm_own_steps_rate_m3_per_day,field_bhp_bar,opm_bhp_bar\n")
        for row in rows:
            f.write(",".join(f"{x!r}" for x in row) + "\n")
    rel = lambda a, b: a / b - 1 if b else 0.0
    what = "injection" if inject else "production"
    print(f"OPM {'at <= 0.25-day steps' if fine else 'at its own steps'} against the field, cumulative {what} and rate"
          + ("; last columns: OPM at its own steps against OPM at <= 0.25-day steps (its time-step error)" if fine else ""))
    print(f"{'t (yr)':>7} {'cum field':>11} {'cum OPM':>11} {'diff':>7} {'rate field':>11} {'rate OPM':>10} {'diff':>7}"
          + (f" {'own steps: cum':>15} {'rate':>7}" if fine else "") + f" {'BHP field/OPM (bar)':>20}")
    worst_cum = worst_rate = 0.0
    marks = (1 / 12, 1, 2, 5, 10)
    for row in rows:
        if not (any(abs(row[0] - y) < 1e-6 for y in marks) or row is rows[-1]):
            continue
        dc, dr = rel(row[2], row[1]), rel(row[5], row[4])
        worst_cum = max(worst_cum, abs(dc))
        worst_rate = max(worst_rate, abs(dr))
        line = f"{row[0]:7.3f} {row[1]:11.1f} {row[2]:11.1f} {100 * dc:6.2f}% {row[4]:11.3f} {row[5]:10.3f} {100 * dr:6.2f}%"
        if fine:
            line += f" {100 * rel(row[3], row[2]):14.2f}% {100 * rel(row[6], row[5]):6.2f}%"
        print(line + f" {row[7]:9.1f} / {row[8]:8.1f}")
    print(f"largest difference: cumulative {100 * worst_cum:.2f}% (tolerance {100 * TOLERANCE:.0f}%)"
          + (f", rate {100 * worst_rate:.2f}% (tolerance {100 * RATE_TOLERANCE:.0f}%)" if args.bhp else "") + f"; {work}/comparison.csv")
    if worst_cum > TOLERANCE:
        fail(f"OPM's cumulative {what} differs by {100 * worst_cum:.2f}% (> {100 * TOLERANCE:.0f}%)")
    if args.bhp and worst_rate > RATE_TOLERANCE:
        fail(f"OPM's rate differs by {100 * worst_rate:.2f}% (> {100 * RATE_TOLERANCE:.0f}%)")
    print("compare_with_flow: PASS")


if __name__ == "__main__":
    main()
