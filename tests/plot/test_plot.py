#!/usr/bin/python3
"""Tests of `porelab plot` (tools/plot/porelab_plot.py), one case per call:

  runs             fixture: the small porescale scenes, two reservoir fields and the quick accuracy
                   table, written into --work (run once before the other cases)
  triaxial         two triaxial runs (0.69 and 2 MPa) on one figure, with the targets CSV and a curve CSV
  oedometer        the oedometer figure and its fragment size distributions
  dissolution      the stressed-dissolution figure
  forecast         the Ewing Bank forecast: series and profiles at --times 1,5,10
  stress_transfer  the Decatur stress-transfer figure
  table            the Ewing Bank table as HDF5 and as CSV, a CSV table with _std spreads, reproducible SVG
  accuracy         the accuracy CSV of the fixture
  bench            bench CSVs of both layouts, written by the test
  calibration      a calibration report (written by the test around the triaxial fixture run)
  unknown          inputs it cannot use: exit status 2 and one 'porelab plot: error:' line, no traceback

Each figure case checks exit 0, that each PNG and SVG exists, is non-empty and was printed, that the
PNG has the PNG signature, and reads the SVG's text back for the axis labels (with units) and legend
entries.  Prints what it checked; exits 1 with a message at the first failure.

Usage: /usr/bin/python3 tests/plot/test_plot.py --case CASE --bin BUILD/bin --work SCRATCH
       [--tool tools/plot/porelab_plot.py] [--data data] [--scenes tests/data/plot]
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run(cmd, timeout=900):
    print("$ " + " ".join(cmd), flush=True)
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise Failure(f"cannot run {cmd[0]}: {e}") from None


def run_ok(cmd, timeout=900):
    p = run(cmd, timeout)
    check(p.returncode == 0, f"exit status {p.returncode} from {' '.join(cmd)}\n--- stdout\n{p.stdout[-3000:]}"
                             f"\n--- stderr\n{p.stderr[-3000:]}")
    return p


def svg_texts(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise Failure(f"{path}: not well-formed SVG ({e})") from None
    return ["".join(e.itertext()).strip() for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "text"]


def plot(args, out, inputs, figures, extra=(), expect_stdout=()):
    """Runs the tool on inputs into out; figures: {stem: [texts the SVG must hold]}."""
    shutil.rmtree(out, ignore_errors=True)
    p = run_ok([sys.executable, args.tool, *inputs, "--out", out, *extra])
    printed = set(p.stdout.split("\n"))
    for stem, labels in figures.items():
        for ext in ("png", "svg"):
            path = os.path.join(out, f"{stem}.{ext}")
            check(os.path.isfile(path), f"{path} was not written (stdout: {p.stdout!r})")
            check(os.path.getsize(path) > 0, f"{path} is empty")
            check(path in printed, f"{path} was not printed on its own line (stdout: {p.stdout!r})")
        with open(os.path.join(out, f"{stem}.png"), "rb") as f:
            check(f.read(8) == PNG_SIGNATURE, f"{stem}.png does not start with the PNG signature")
        texts = svg_texts(os.path.join(out, f"{stem}.svg"))
        for label in labels:
            check(any(label in t for t in texts), f"{stem}.svg has no text '{label}'; its texts: {texts}")
        print(f"ok {stem}.png / {stem}.svg: {len(labels)} labels: " + " | ".join(labels))
    for text in expect_stdout:
        check(text in p.stdout, f"stdout lacks '{text}': {p.stdout!r}")
        print(f"ok stdout has '{text}'")
    return p


def work_dir(args, name):
    path = os.path.join(args.work, name)
    check(os.path.isdir(path), f"{path} is missing: run the 'runs' case first")
    return path


# ---------------------------------------------------------------- cases

def case_runs(args):
    porescale, reservoir = os.path.join(args.bin, "porescale"), os.path.join(args.bin, "reservoir")
    os.makedirs(args.work, exist_ok=True)
    for name, scene, extra in (("triaxial", "triaxial_small.toml", []),
                               ("triaxial_2MPa", "triaxial_small.toml", ["--set", 'test.confining_stress="2 MPa"']),
                               ("oedometer", "oedometer_small.toml", []),
                               ("dissolution", "dissolution_small.toml", [])):
        run_ok([porescale, "run", os.path.join(args.scenes, scene), "--out", os.path.join(args.work, name),
                "--overwrite", "--threads", "1", *extra])
        print(f"ok {name}")
    for name, field in (("ewing_bank", "ewing_bank.toml"), ("decatur", "decatur_stress_transfer.toml")):
        run_ok([reservoir, "run", os.path.join(args.data, "fields", field), "--out", os.path.join(args.work, name),
                "--overwrite"])
        print(f"ok {name}")
    run_ok([porescale, "accuracy", "--quick", "--csv", os.path.join(args.work, "accuracy.csv")])
    print("ok accuracy.csv")
    run_ok([reservoir, "accuracy", "--quick", "--csv", os.path.join(args.work, "reservoir_accuracy.csv")])
    print("ok reservoir_accuracy.csv")


AXIAL = "axial strain εₐ (%)"
SIGMA_V = "vertical effective stress σ′ᵥ (MPa)"


def case_triaxial(args):
    out = os.path.join(args.work, "plots", "triaxial")
    curve = os.path.join(args.work, "lab_curve.csv")
    with open(curve, "w", encoding="utf-8") as f:
        f.write("# a made-up laboratory curve\n# label = lab curve\naxial_strain_percent,deviatoric_stress_MPa\n"
                "0,0\n0.2,10\n0.4,21\n0.6,29\n0.8,24\n1.0,12\n")
    si_curve = os.path.join(args.work, "si_curve.csv")
    with open(si_curve, "w", encoding="utf-8") as f:
        f.write("axial_strain_1,deviatoric_stress_Pa\n0,0\n0.003,1.5e7\n0.006,2.8e7\n0.009,2.0e7\n")
    plot(args, out, [work_dir(args, "triaxial"), work_dir(args, "triaxial_2MPa")],
         {"triaxial": [AXIAL, "deviatoric stress q (MPa)", "strain εᵥ, εᵣ (%)", "broken bonds (count)",
                       "σ₃ = 0.69 MPa", "σ₃ = 2 MPa", "seed DEM", "experiment", "lab curve", "si_curve", "peak",
                       "residual",
                       "E = ", "ν = ", "volumetric εᵥ", "radial εᵣ", "tensile", "shear", "mixed (both)"]},
         extra=["--reference", os.path.join(args.data, "reference", "entrada_triaxial_targets.csv"),
                "--reference", curve, "--reference", si_curve],
         expect_stdout=["reference: σ₃ = 0.69 MPa: peak", "seed DEM", "experiment"])
    plot(args, out + "_labels", [work_dir(args, "triaxial")], {"triaxial": ["my run"]}, extra=["--label", "my run"])


def case_oedometer(args):
    plot(args, os.path.join(args.work, "plots", "oedometer"), [work_dir(args, "oedometer")],
         {"oedometer": [SIGMA_V, "porosity φ, Eq. 6.2 (–)", "k/k₀ (–)", "K₀ = σₕ/σᵥ (–)", "grain diameter Dₐ (µm)",
                        "loading", "unloading", "recorded, loading", "recorded, unloading"],
          "oedometer_fragments": ["fragment size (µm)", "volume percent passing (%)", "σ′ᵥ = ", "MPa unloading"]})


def case_dissolution(args):
    plot(args, os.path.join(args.work, "plots", "dissolution"), [work_dir(args, "dissolution")],
         {"dissolution": ["bond radius ratio λ (–)", "vertical strain ε_zz (%)", "horizontal stress ratio σ/σ₀ (–)",
                          "σ_zz = 30 MPa", "equilibrated point"]})


def case_forecast(args):
    plot(args, os.path.join(args.work, "plots", "forecast"), [work_dir(args, "ewing_bank")],
         {"forecast_series": ["time (yr)", "rate (m³/d)", "bottom-hole pressure (MPa)", "pressure (MPa)",
                              "compaction, subsidence (m)", "k/k₀ (–)", "mean pressure", "well-cell pressure",
                              "subsidence", "BHP limit reached"],
          "forecast_profiles": ["radius r (m)", "pore pressure p (MPa)", SIGMA_V, "porosity φ (–)", "k/k₀ (–)",
                                "compaction (m)", "t = 1 yr", "t = 5 yr", "t = 10 yr"]},
         extra=["--times", "1,5,10"])


def case_stress_transfer(args):
    plot(args, os.path.join(args.work, "plots", "stress_transfer"), [work_dir(args, "decatur")],
         {"stress_transfer": ["time (yr)", "Coulomb stress change ΔCFS (MPa)", "horizontal stress change Δσₕ (MPa)",
                              "bond radius ratio λ (–)", "caprock", "reservoir", "bedrock", "threshold"]})


TABLE_LABELS = [SIGMA_V, "porosity φ (–)", "vertical strain ε_zz (%)", "permeability k (mD)", "k/k₀ (–)",
                "K₀ = σₕ/σᵥ (–)"]


def case_table(args):
    tables = os.path.join(args.data, "tables")
    out = os.path.join(args.work, "plots", "table")
    for ext in ("h5", "csv"):
        path = os.path.join(tables, f"ewing_bank_closed_form.{ext}")
        plot(args, f"{out}_{ext}", [path], {"table_ewing_bank_closed_form": TABLE_LABELS + [os.path.basename(path)]})
    first = open(os.path.join(f"{out}_h5", "table_ewing_bank_closed_form.svg"), "rb").read()
    plot(args, f"{out}_h5", [os.path.join(tables, "ewing_bank_closed_form.h5")], {"table_ewing_bank_closed_form": []})
    again = open(os.path.join(f"{out}_h5", "table_ewing_bank_closed_form.svg"), "rb").read()
    check(first == again, "the SVG differs between two runs on the same table")
    print("ok the SVG is the same byte for byte on a second run")
    spread = os.path.join(args.work, "replicates.csv")
    with open(spread, "w", encoding="utf-8") as f:
        f.write("# kind = uniaxial_strain\n# provenance = made up by test_plot.py\n"
                "effective_stress_Pa,porosity,porosity_std,permeability_m2,count\n"
                "5e6,0.40,0.004,1e-12,3\n2e7,0.39,0.005,8e-13,3\n4e7,0.37,0.006,5e-13,3\n")
    plot(args, f"{out}_std", [spread], {"table_replicates": [SIGMA_V, "porosity φ (–)", "mean ± std",
                                                             "permeability k (mD)"]})


def case_accuracy(args):
    """porescale's and the reservoir's accuracy CSVs (one layout: knob, value, metric, ...)."""
    for name in ("accuracy", "reservoir_accuracy"):
        path = os.path.join(args.work, name + ".csv")
        check(os.path.isfile(path), f"{path} is missing: run the 'runs' case first")
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        lines = []
        for r in rows:
            line = f"{r['knob']}: {r['metric']}"
            if float(r["relative_error_1"]) != 0 and line not in lines:
                lines.append(line)
        check(lines, f"{path} has no row with a non-zero error")
        plot(args, os.path.join(args.work, "plots", name), [path],
             {"accuracy": ["wall time (s)", "|relative error| (–)"] + lines})


def case_bench(args):
    bonded = os.path.join(args.work, "bench_bonded.csv")
    with open(bonded, "w", encoding="utf-8") as f:
        f.write("code,threads,steps,seconds_s,particle_steps_per_s,bond_steps_per_s,bonds_1,broken_1,"
                "contacts_per_particle_1\nporelab,1,200,1.0,1.6e6,4.2e6,21000,0,5.1\n"
                "porelab,2,200,0.55,2.9e6,7.6e6,21000,0,5.1\nyade,1,200,6.1,2.6e5,,21000,,\n"
                "yade,2,200,3.3,4.8e5,,21000,,\n")
    plot(args, os.path.join(args.work, "plots", "bench_bonded"), [bonded],
         {"bench": ["threads (–)", "particle throughput (10⁶ particle-steps/s)",
                    "bond throughput (10⁶ bond-steps/s)", "porelab", "yade"]})
    packing = os.path.join(args.work, "bench.csv")
    with open(packing, "w", encoding="utf-8") as f:
        f.write("code,phase,threads,round,steps,seconds_s,particle_steps_per_s,contacts_per_particle_1\n"
                "porelab,settle,1,1,100,0.5,2.0e6,2.1\nporelab,dense,1,1,100,0.6,1.7e6,5.9\n"
                "liggghts,settle,1,1,100,0.9,1.1e6,2.1\nliggghts,dense,1,1,100,1.1,0.9e6,5.9\n"
                "porelab,settle,2,1,100,0.27,3.7e6,2.1\nporelab,dense,2,1,100,0.31,3.2e6,5.9\n")
    plot(args, os.path.join(args.work, "plots", "bench"), [packing],
         {"bench": ["threads (–)", "porelab settle", "porelab dense", "liggghts settle"]})


def case_calibration(args):
    """A calibrate output directory: report.json and trajectory.csv written here, its curve against
    the triaxial fixture run."""
    import json
    out = os.path.join(args.work, "calibration_report")
    os.makedirs(out, exist_ok=True)
    curve = os.path.join(out, "lab_curve.csv")
    with open(curve, "w", encoding="utf-8") as f:
        f.write("# a lab curve\naxial_strain_percent,deviatoric_stress_MPa\n0.1,5\n0.2,10\n0.3,14\n")
    with open(os.path.join(out, "trajectory.csv"), "w", encoding="utf-8") as f:
        f.write("evaluation_1,level_1,start_1,phase_1,bonds_youngs_Pa,objective_1,new_runs_1,failed_runs_1,wall_s\n"
                "1,0,0,0,4e9,120,1,0,1.0\n2,0,0,0,5e9,30,1,0,1.0\n3,0,0,0,4.5e9,2,1,0,1.0\n4,0,-1,1,4.7e9,3,1,0,1.0\n")
    report = {"format": "porelab calibration report 1", "name": "plot check",
              "fit": [{"test": "0.69 MPa", "quantity": "peak_Pa", "simulated": 61e6, "data": 60e6, "misfit": 0.0167, "source": "value"}],
              "prediction": [{"test": "6.9 MPa", "quantity": "peak_Pa", "simulated": 100e6, "data": 115e6, "misfit": -0.13,
                              "source": "value"}],
              "curves": [{"test": "0.69 MPa", "file": curve, "x": "axial_strain_percent", "y": "deviatoric_stress_MPa",
                          "series_x": "axial_strain_1", "series_y": "deviatoric_stress_Pa"}],
              "runs_at_optimum": {"0.69 MPa": {"dir": work_dir(args, "triaxial"), "role": "fit"}}}
    with open(os.path.join(out, "report.json"), "w", encoding="utf-8") as f:
        json.dump(report, f)
    plot(args, os.path.join(args.work, "plots", "calibration"), [out],
         {"calibration": ["evaluation", "best so far", "simulated / data (1)", "fitted", "blind prediction",
                          "0.69 MPa: peak_Pa", "6.9 MPa: peak_Pa", "lab", "simulated at the optimum", "axial strain"]})


def case_unknown(args):
    base = os.path.join(args.work, "unknown")
    shutil.rmtree(base, ignore_errors=True)
    empty, unrelated, damaged = (os.path.join(base, n) for n in ("empty", "unrelated", "damaged"))
    for d in (empty, unrelated, damaged):
        os.makedirs(d)
    with open(os.path.join(unrelated, "notes.txt"), "w") as f:
        f.write("not a porelab output\n")
    with open(os.path.join(damaged, "summary.json"), "w") as f:
        f.write('{"name": "cut short", "porelab_version": "0.1.0", "steps": 10, "test": {"kind": ')
    with open(os.path.join(damaged, "series.csv"), "w") as f:
        f.write("time_s,step_1\n0,0\n")
    bad_h5 = os.path.join(base, "tables.h5")
    with open(bad_h5, "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 40)
    accuracy = os.path.join(base, "accuracy.csv")
    with open(accuracy, "w") as f:
        f.write("knob,value,metric,relative_error_1,wall_s,steps_1,dt_s,neighbour_builds_1\nsafety,0.2,m,0.01,1,1,1,\n")
    table = os.path.join(args.data, "tables", "ewing_bank_closed_form.csv")
    missing = os.path.join(base, "missing")
    cases = [("an empty directory", [empty], empty), ("a directory with an unrelated file", [unrelated], unrelated),
             ("a missing path", [missing], missing), ("a damaged summary.json", [damaged], damaged),
             ("a damaged HDF5 file", [bad_h5], bad_h5),
             ("kinds that cannot share a figure", [table, accuracy], accuracy),
             ("an unknown option", [table, "--no-such-option"], "--no-such-option"),
             ("--times that a table does not take", [table, "--times", "1"], "--times")]
    for what, argv, path in cases:
        p = run([sys.executable, args.tool, *argv, "--out", os.path.join(base, "out")])
        check(p.returncode == 2, f"{what}: exit status {p.returncode}, expected 2 (stderr: {p.stderr!r})")
        check("porelab plot: error:" in p.stderr, f"{what}: stderr lacks 'porelab plot: error:': {p.stderr!r}")
        check(path in p.stderr, f"{what}: stderr does not name {path}: {p.stderr!r}")
        check("Traceback" not in p.stderr + p.stdout, f"{what}: a Python traceback: {p.stderr!r}")
        print(f"ok {what}: exit 2, {p.stderr.strip().splitlines()[-1]}")


CASES = {"calibration": case_calibration, "runs": case_runs, "triaxial": case_triaxial, "oedometer": case_oedometer, "dissolution": case_dissolution,
         "forecast": case_forecast, "stress_transfer": case_stress_transfer, "table": case_table,
         "accuracy": case_accuracy, "bench": case_bench, "unknown": case_unknown}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--case", required=True, choices=sorted(CASES))
    parser.add_argument("--bin", default=os.path.join(REPO, "build", "bin"), help="directory of porescale, reservoir")
    parser.add_argument("--tool", default=os.path.join(REPO, "tools", "plot", "porelab_plot.py"))
    parser.add_argument("--work", required=True, help="scratch directory shared by the cases")
    parser.add_argument("--data", default=os.path.join(REPO, "data"))
    parser.add_argument("--scenes", default=os.path.join(REPO, "tests", "data", "plot"))
    args = parser.parse_args()
    args.work = os.path.abspath(args.work)
    try:
        CASES[args.case](args)
    except Failure as e:
        print(f"FAIL {args.case}: {e}", file=sys.stderr)
        return 1
    print(f"PASS {args.case}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
