#!/usr/bin/python3
"""porelab plot: figures (PNG at 150 dpi and SVG with text kept as text) of porelab outputs.

Usage:
  porelab_plot.py PATH [PATH ...] [--out DIR] [--reference FILE]... [--times LIST] [--label TEXT]...

What PATH may be, and what is written for it:
  porescale run directory (summary.json + series.csv [+ run.h5]), by summary test.kind:
    triaxial (a UCS when the confining stress is 0)  triaxial.{png,svg}: q, εᵥ and εᵣ, cracks by mode
        against εₐ over the shear stage; E and ν tangents at 40 % of peak; peak and residual.
        --reference CURVE.csv (strain and stress columns with unit suffixes _1/_percent and
        _Pa/_kPa/_MPa/_GPa, optional '# label = ...') is drawn dashed on the q panel;
        --reference TARGETS.csv (confining_MPa, peak_MPa_exp, youngs_GPa_dem_seed, ...) adds each
        run's matching row (confining stress within 1 %) and prints a comparison per run.
    uniaxial_strain  oedometer.{png,svg}: φ (Eq. 6.2), k/k₀, K₀, Dₐ against σ′ᵥ, loading and
        unloading; oedometer_fragments.{png,svg}: fragment size distributions of run.h5 frames.
    stressed_dissolution  dissolution.{png,svg}: ε_zz and σ/σ₀ against λ (or V_diss).
    no lab test  energy_walls.{png,svg}: energies (log) and wall stresses against time.
  reservoir output directory (summary.json + forecast.csv / forecast.h5 / stress_transfer.csv):
    forecast_series.{png,svg} (rate, BHP, pressures, compaction, subsidence, k/k₀ against time),
    forecast_profiles.{png,svg} (profiles at --times "1,5,10" years; default first, 3 between, last),
    stress_transfer.{png,svg} (ΔCFS, Δσₕ per layer and λ against time).
  constitutive table: an .h5 with tables/<name>/<column>, a table .csv ('# kind = ...' lines, then a
    header), or a directory holding tables.h5 or exactly one table file: table_<name>.{png,svg}.
  calibrate output directory (report.json + trajectory.csv): calibration.{png,svg}: the objective against
    evaluation, simulated / data of every target at the optimum (fitted and blind), each lab curve
    against its run at the optimum.
  porescale bench --csv file: bench.{png,svg};  porescale accuracy --csv file: accuracy.{png,svg}.

Several PATHs of one kind share the figures, one colour per run, each labelled from the run
(σ₃ = 0.69 MPa, σ_zz = 30 MPa, the run's name); --label TEXT replaces those labels in order.
Output goes to --out, else into the first PATH when it is a directory, else beside the file; each
written file is printed on its own line.  Anything that cannot be used exits with status 2 and
'porelab plot: error: <path>: <why>' on stderr.
"""
import argparse
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

try:
    import plot_calibration
    import plot_lab
    import plot_misc
    import plot_reservoir
    from plot_common import PlotError, csv_header, open_h5, read_csv, read_summary, read_tables
except ImportError as e:  # numpy, matplotlib and h5py come with Debian's python3-* packages
    print(f"porelab plot: error: {sys.executable}: cannot import {e.name} (run with /usr/bin/python3, which has "
          "python3-matplotlib, python3-numpy and python3-h5py)", file=sys.stderr)
    sys.exit(2)

LOOKS_FOR = ("looks for a porescale run directory (summary.json + series.csv), a reservoir directory "
             "(summary.json + forecast.csv, forecast.h5 or stress_transfer.csv), a constitutive table "
             "(.h5 with tables/, .csv with '# kind = ...'), or a bench / accuracy CSV")

KIND_TEXT = {"triaxial": "a triaxial run", "oedometer": "an oedometer run", "dissolution": "a stressed-dissolution run",
             "run": "a porescale run without a lab test", "reservoir": "a reservoir output", "table": "a constitutive table",
             "bench": "a bench CSV", "accuracy": "an accuracy CSV",
             "calibration": "a calibration report"}

RUN_FILES = ("summary.json", "series.csv", "run.h5", "run.xdmf", "forecast.csv", "forecast.h5",
             "stress_transfer.csv", "profiles.csv")


# ---------------------------------------------------------------- detection: one function per kind

def detect_porescale_run(path):
    """A porescale run directory: {'kind': triaxial | oedometer | dissolution | run, ...} or None."""
    summary, series = os.path.join(path, "summary.json"), os.path.join(path, "series.csv")
    if not os.path.isdir(path) or not os.path.isfile(summary) or not os.path.isfile(series):
        return None
    s = read_summary(summary)
    if "porelab_version" not in s and "steps" not in s:
        return None
    test = s.get("test") if isinstance(s.get("test"), dict) else {}
    kind = {"triaxial": "triaxial", "uniaxial_strain": "oedometer",
            "stressed_dissolution": "dissolution"}.get(test.get("kind"), "run")
    cols = read_csv(series)
    if "time_s" not in cols or len(cols["time_s"]) == 0:
        raise PlotError(series, "no rows, or no time_s column (expects porescale's series.csv)")
    return {"kind": kind, "path": path, "summary": s, "series": cols, "name": s.get("name") or os.path.basename(path)}


def detect_reservoir(path):
    """A reservoir output directory with a forecast and/or stress transfer, or None."""
    summary = os.path.join(path, "summary.json")
    if not os.path.isdir(path) or not os.path.isfile(summary):
        return None
    files = {f: os.path.isfile(os.path.join(path, f)) for f in ("forecast.csv", "forecast.h5", "stress_transfer.csv")}
    if not any(files.values()):
        return None
    s = read_summary(summary)
    desc = {"kind": "reservoir", "path": path, "summary": s,
            "name": s.get("title") or s.get("name") or os.path.basename(path)}
    if files["forecast.h5"]:
        h5 = os.path.join(path, "forecast.h5")
        with open_h5(h5) as f:
            for group in ("series", "profiles", "stress_transfer"):
                desc["h5_" + group] = group in f and len(f[group]) > 0
        if not (files["forecast.csv"] or files["stress_transfer.csv"] or desc["h5_series"] or desc["h5_stress_transfer"]
                or desc["h5_profiles"]):
            raise PlotError(h5, "no series/, profiles/ or stress_transfer/ group")
    return desc


def _table_file(path):
    low = path.lower()
    if low.endswith((".h5", ".hdf5")):
        with open_h5(path) as f:
            return "tables" in f
    if low.endswith(".csv"):
        try:
            with open(path, encoding="utf-8") as f:
                head = [line.strip() for line in f.readlines(8192) if line.startswith("#")]
        except (OSError, UnicodeDecodeError):
            return False
        return any(line.lstrip("# ").startswith("kind") and "=" in line for line in head)
    return False


def detect_table(path):
    """A constitutive table file, or a directory with tables.h5 or exactly one table file, or None."""
    if os.path.isdir(path):
        if os.path.isfile(os.path.join(path, "tables.h5")):
            path = os.path.join(path, "tables.h5")
        else:
            found = [os.path.join(path, f) for f in sorted(os.listdir(path))
                     if f.lower().endswith((".h5", ".hdf5", ".csv")) and os.path.isfile(os.path.join(path, f))]
            found = [f for f in found if _table_file(f)]
            if len(found) > 1:
                raise PlotError(path, f"{len(found)} table files here ({', '.join(map(os.path.basename, found))}): "
                                      "name one")
            if not found:
                return None
            path = found[0]
    elif not _table_file(path):
        return None
    return {"kind": "table", "path": path, "tables": read_tables(path), "name": os.path.basename(path)}


def _csv_with(path, columns):
    if not os.path.isfile(path) or not path.lower().endswith(".csv"):
        return None
    header = csv_header(path)
    return header if header and all(c in header for c in columns) else None


def detect_bench(path):
    if not _csv_with(path, ("code", "threads", "particle_steps_per_s")):
        return None
    return {"kind": "bench", "path": path, "csv": read_csv(path), "name": os.path.basename(path)}


def detect_accuracy(path):
    if not _csv_with(path, ("knob", "value", "metric", "relative_error_1", "wall_s")):
        return None
    return {"kind": "accuracy", "path": path, "csv": read_csv(path), "name": os.path.basename(path)}


DETECTORS = (detect_porescale_run, detect_reservoir, plot_calibration.detect_calibration, detect_table, detect_bench, detect_accuracy)


def detect(path):
    if not os.path.exists(path):
        raise PlotError(path, "no such file or directory")
    if os.path.isfile(path) and os.path.basename(path) in RUN_FILES:
        path = os.path.dirname(os.path.abspath(path))  # a file of a run directory: the directory
    if os.path.isdir(path) and not os.listdir(path):
        raise PlotError(path, f"empty directory; {LOOKS_FOR}")
    for detector in DETECTORS:
        desc = detector(path)
        if desc is not None:
            return desc
    if os.path.isfile(os.path.join(path, "summary.json")):
        read_summary(os.path.join(path, "summary.json"))  # a damaged one is the reason
        raise PlotError(path, "has summary.json but no series.csv (porescale run) nor forecast.csv, forecast.h5 "
                              "or stress_transfer.csv (reservoir)")
    if os.path.isfile(path) and os.path.getsize(path) == 0:
        raise PlotError(path, f"empty file; {LOOKS_FOR}")
    raise PlotError(path, f"not a porelab output this tool knows; {LOOKS_FOR}")


# ---------------------------------------------------------------- dispatch

def default_label(run):
    return {"triaxial": plot_lab.triaxial_label, "oedometer": plot_lab.oedometer_label,
            "dissolution": plot_lab.dissolution_label, "run": plot_lab.run_label,
            "reservoir": plot_reservoir.reservoir_label, "bench": plot_misc.bench_label}.get(
        run["kind"], lambda r: os.path.basename(r["path"]))(run)


def plot(runs, out, args):
    kind = runs[0]["kind"]
    if args.reference and kind != "triaxial":
        raise PlotError(args.reference[0], f"--reference applies to triaxial runs, not to {KIND_TEXT[kind]}")
    if args.times is not None and kind != "reservoir":
        raise PlotError(runs[0]["path"], f"--times applies to reservoir forecasts, not to {KIND_TEXT[kind]}")
    draw = {
        "triaxial": lambda: plot_lab.plot_triaxial(runs, out, args.reference),
        "oedometer": lambda: plot_lab.plot_oedometer(runs, out),
        "dissolution": lambda: plot_lab.plot_dissolution(runs, out),
        "run": lambda: plot_lab.plot_run(runs, out),
        "reservoir": lambda: plot_reservoir.plot_forecast(runs, out, args.times),
        "table": lambda: plot_misc.plot_tables(runs, out),
        "bench": lambda: plot_misc.plot_bench(runs, out),
        "accuracy": lambda: plot_misc.plot_accuracy(runs, out),
        "calibration": lambda: plot_calibration.plot_calibration(runs, out),
    }
    return draw[kind]()


def parse_times(text):
    try:
        values = [float(v) for v in text.replace(";", ",").split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of years") from None
    if not values or any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"'{text}' is not a list of non-negative years")
    return values


def main(argv=None):
    parser = argparse.ArgumentParser(prog="porelab plot", description=__doc__.split("\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="\n".join(__doc__.split("\n")[2:]))
    parser.add_argument("paths", nargs="+", metavar="PATH", help="run directory, table or CSV to plot")
    parser.add_argument("--out", metavar="DIR", help="directory for the figures")
    parser.add_argument("--reference", action="append", default=[], metavar="FILE",
                        help="triaxial reference: a curve CSV or a targets CSV (repeatable)")
    parser.add_argument("--times", type=parse_times, metavar="LIST", help="profile times in years, e.g. 1,5,10")
    parser.add_argument("--label", action="append", default=[], metavar="TEXT",
                        help="curve label of each PATH in order (repeatable)")
    args = parser.parse_args(argv)
    if len(args.label) > len(args.paths):
        parser.error(f"{len(args.label)} --label for {len(args.paths)} PATHs")
    current = args.paths[0]
    try:
        runs = []
        for path in args.paths:
            current = path
            runs.append(detect(path))
        for run, path in zip(runs, args.paths):
            if run["kind"] != runs[0]["kind"]:
                raise PlotError(path, f"holds {KIND_TEXT[run['kind']]}, {args.paths[0]} {KIND_TEXT[runs[0]['kind']]}: "
                                      "they cannot share a figure (plot them separately)")
        for i, run in enumerate(runs):
            run["label"] = args.label[i] if i < len(args.label) else default_label(run)
        labels = [r["label"] for r in runs]
        for i, run in enumerate(runs):  # repeated labels get their directory name
            if labels.count(run["label"]) > 1 and i >= len(args.label):
                run["label"] += f" ({os.path.basename(os.path.normpath(run['path']))})"
        first = args.paths[0]
        out = args.out or (first if os.path.isdir(first) else os.path.dirname(os.path.abspath(first)))
        current = out
        try:
            os.makedirs(out, exist_ok=True)
        except OSError as e:
            raise PlotError(out, f"cannot create the output directory ({e})") from None
        current = args.paths[0]
        plot(runs, out, args)
    except PlotError as e:
        print(f"porelab plot: error: {e.path}: {e.why}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader of stdout went away (e.g. `| head`): the figures are written
        sys.stdout = None
        return 0
    except Exception as e:  # an input this tool did not foresee: still one line, no traceback
        print(f"porelab plot: error: {current}: cannot plot ({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
