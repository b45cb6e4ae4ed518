"""porelab plot: the figure of a calibration report (calibrate run --out DIR)."""
import json
import math
import os

import numpy as np

from plot_common import PlotError, colour, legend, log_axis, new_figure, quantity, read_csv, save


def detect_calibration(path):
    """A calibrate output directory (report.json of format 'porelab calibration report'), or None."""
    report = os.path.join(path, "report.json")
    if not os.path.isdir(path) or not os.path.isfile(report):
        return None
    try:
        with open(report, encoding="utf-8") as f:
            r = json.load(f)
    except (OSError, ValueError) as e:
        raise PlotError(report, f"cannot read ({e})") from None
    if not str(r.get("format", "")).startswith("porelab calibration report"):
        return None
    return {"kind": "calibration", "path": path, "report": r, "name": r.get("name") or os.path.basename(path)}


def plot_calibration(runs, out):
    """calibration.{png,svg}: the objective against evaluation; simulated against data for every
    target and curve mean at the optimum (fit and held-out); each lab curve against its run."""
    if len(runs) > 1:
        raise PlotError(runs[1]["path"], "one calibration at a time")
    run = runs[0]
    r = run["report"]
    traj_path = os.path.join(run["path"], "trajectory.csv")
    if not os.path.isfile(traj_path):
        raise PlotError(run["path"], "no trajectory.csv")
    traj = read_csv(traj_path)
    curves = _curves(r)
    fig, axes = new_figure(1, 2 + len(curves), f"Calibration: {run['name']}")
    ax = axes[0]
    ev, obj, phase = traj["evaluation_1"], traj["objective_1"], traj["phase_1"]
    search = (phase == 0) & (obj < 1e11)
    if search.any():
        ax.plot(ev[search], obj[search], "o", ms=3, color="0.5", label="evaluation")
        ax.plot(ev[search], np.minimum.accumulate(obj[search]), "-", color="C0", label="best so far")
        if (obj[search] > 0).all():
            log_axis(ax, "y")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective Σ r² (1)")
    legend(ax, fontsize=7)
    ax = axes[1]
    rows = [(row, False) for row in r.get("fit", [])] + [(row, True) for row in r.get("prediction", [])]
    labels = []
    for i, (row, held_out) in enumerate(rows):
        if row.get("simulated") is None or not row.get("data"):
            continue
        ratio = row["simulated"] / row["data"]
        ax.plot([i], [ratio], "s" if held_out else "o", color="C3" if held_out else "C0",
                label=("blind prediction" if held_out else "fitted") if not any(h == held_out for _, h in rows[:i]) else None)
        labels.append((i, f"{row['test']}: {row['quantity']}"))
    ax.axhline(1.0, color="0.3", lw=0.8)
    ax.set_xticks([i for i, _ in labels])
    ax.set_xticklabels([t for _, t in labels], rotation=60, ha="right", fontsize=6)
    ax.set_ylabel("simulated / data (1)")
    ax.ticklabel_format(axis="y", useOffset=False)
    legend(ax, fontsize=7)
    for ax, (name, curve, dirpath) in zip(axes[2:], curves):
        lab = read_csv(curve["file"])
        xq, xf = quantity(curve["x"], lab[curve["x"]])
        yq, yf = quantity(curve["y"], lab[curve["y"]])
        ax.plot(lab[curve["x"]], lab[curve["y"]], "o", ms=3, mfc="none", color="k", label="lab", zorder=3)
        series = os.path.join(dirpath, "series.csv")
        if os.path.isfile(series):
            s = read_csv(series)
            sx, sy = s[curve["series_x"]], s[curve["series_y"]]
            lx, lfx = _si_factor(curve["x"]), _si_factor(curve["y"])
            ax.plot(sx / lx, sy / lfx, "-", color=colour(0), label="simulated at the optimum")
        ax.set_xlabel(xq)
        ax.set_ylabel(yq)
        ax.set_title(name, fontsize=8)
        legend(ax, fontsize=7)
    return save(fig, out, "calibration")


def _si_factor(column):
    unit = column.rsplit("_", 1)[-1]
    return {"1": 1.0, "percent": 0.01, "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "m": 1.0, "mm": 1e-3, "um": 1e-6,
            "N": 1.0, "kN": 1e3}.get(unit, math.nan)


def _curves(r):
    """(test name, curve entry, run directory at the optimum) for every curve of the report."""
    return [(cv["test"], cv, r.get("runs_at_optimum", {}).get(cv["test"], {}).get("dir", "")) for cv in r.get("curves", [])]
