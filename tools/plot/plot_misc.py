"""Figures of constitutive tables (every column against the axis, mean ± std bands), of
`porescale bench --csv` (throughput against threads) and of `porescale accuracy --csv` (|relative
error| against wall time)."""
import math
import os
import re
import textwrap

import numpy as np

from plot_common import PlotError, colour, fmt, legend, log_axis, new_figure, proxy, quantity, save

COUNT_COLUMNS = ("count", "replicates", "n", "count_1", "replicates_1")


def plot_tables(runs, out):
    """One figure per table; the same table (kind, axis, name) from several files shares a figure."""
    groups = {}
    for run in runs:
        for table in run["tables"]:
            groups.setdefault((table.meta.get("kind", ""), table.axis, table.name), []).append((run, table))
    paths, stems = [], set()
    for (kind, axis, name), members in groups.items():
        stem = "table_" + re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
        while stem in stems:
            stem += "_2"
        stems.add(stem)
        paths += _plot_table(kind, axis, name, members, out, stem)
    return paths


def _plot_table(kind, axis, name, members, out, stem):
    first = members[0][1]
    columns = [c for c in first.names() if c != axis and not c.endswith("_std") and c not in COUNT_COLUMNS]
    ncols = min(3, max(1, len(columns)))
    nrows = max(1, math.ceil(len(columns) / ncols))
    fig, axes = new_figure(nrows, ncols, f"Table {name} ({kind or 'no kind'})", size=(4.2, 3.1))
    xlabel, fx = quantity(axis, first[axis])
    for i, (run, table) in enumerate(members):
        x = table[axis] * fx
        order = np.argsort(x)
        for ax, col in zip(axes, columns):
            if col not in table:
                continue
            label, f = quantity(col, first[col])
            y = table[col] * f
            ax.plot(x[order], y[order], color=colour(i), marker=".", ms=4, lw=1.2, label=run["label"])
            std = table.numeric(col + "_std")
            if std is not None and np.isfinite(std).any():
                ax.fill_between(x[order], (y - std * f)[order], (y + std * f)[order], color=colour(i), alpha=0.2,
                                lw=0, label=f"{run['label']}: mean ± std" if len(members) > 1 else "mean ± std")
            ax.set(xlabel=xlabel, ylabel=label)
            positive = y[np.isfinite(y)]
            if positive.size and positive.min() > 0 and positive.max() / positive.min() > 100:
                log_axis(ax, "y")
    for ax in axes[len(columns):]:
        ax.axis("off")
    for k, ax in enumerate(axes[: len(columns)]):
        if k == 0 or any("std" in label for label in ax.get_legend_handles_labels()[1]):
            legend(ax)
    provenance = first.meta.get("provenance")
    if provenance:
        text = textwrap.shorten(provenance, 400, placeholder=" …")
        fig.text(0.01, 0.005, "\n".join(textwrap.wrap("provenance: " + text, 60 * ncols)), fontsize=6.5, va="bottom")
    return save(fig, out, stem, rect=(0, 0.3 / fig.get_figheight() if provenance else 0, 1, 1))


def bench_label(run):
    return os.path.basename(run["path"])


def plot_bench(runs, out):
    """Median throughput over rounds per (code, phase) against threads; bond-steps/s where present."""
    rates = [("particle_steps_per_s", "particle"), ("bond_steps_per_s", "bond")]
    present = [(c, l) for c, l in rates if any(np.isfinite(r["csv"].numeric(c)).any() for r in runs
                                               if r["csv"].numeric(c) is not None)]
    fig, axes = new_figure(1, len(present), "Benchmark — " + ", ".join(bench_label(r) for r in runs))
    for ax, (col, what) in zip(axes, present):
        top = max(np.nanmax(r["csv"].numeric(col)) for r in runs if r["csv"].numeric(col) is not None)
        scale, prefix = (1e-6, "10⁶ ") if top >= 1e5 else (1.0, "")
        label = f"{what} throughput ({prefix}{what}-steps/s)"
        values = []
        k = 0
        for run in runs:
            c = run["csv"]
            codes = c["code"]
            phases = c.get("phase") or [""] * len(codes)
            threads, rate = c["threads"], c.numeric(col)
            for key in dict.fromkeys(zip(codes, phases)):
                rows = [j for j in range(len(codes)) if (codes[j], phases[j]) == key and math.isfinite(rate[j])]
                ts = sorted({threads[j] for j in rows})
                if not ts:
                    continue
                med = [scale * float(np.median([rate[j] for j in rows if threads[j] == t])) for t in ts]
                name = " ".join(x for x in key if x) + (f" ({bench_label(run)})" if len(runs) > 1 else "")
                ax.plot(ts, med, marker="o", color=colour(k), lw=1.3, label=name)
                values += med
                k += 1
        if values and min(values) > 0 and max(values) / min(values) > 10:
            log_axis(ax, "y")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.set(xlabel="threads (–)", ylabel=label)
        legend(ax)
    return save(fig, out, "bench")


def plot_accuracy(runs, out):
    """|relative error| against wall time on log-log axes, one line per (knob, metric)."""
    fig, (ax,) = new_figure(1, 1, "Accuracy against cost — " + ", ".join(os.path.basename(r["path"]) for r in runs),
                            size=(7.5, 5.2))
    k, skipped = 0, 0
    for run in runs:
        c = run["csv"]
        knobs, metrics = c["knob"], c["metric"]
        values, err, wall = c["value"], c.numeric("relative_error_1"), c.numeric("wall_s")
        for key in dict.fromkeys(zip(knobs, metrics)):
            rows = [j for j in range(len(knobs)) if (knobs[j], metrics[j]) == key]
            good = [j for j in rows if err[j] != 0 and math.isfinite(err[j]) and wall[j] > 0]
            skipped += len(rows) - len(good)
            if not good:
                continue
            x, y = [wall[j] for j in good], [abs(err[j]) for j in good]
            name = f"{key[0]}: {key[1]}" + (f" ({os.path.basename(run['path'])})" if len(runs) > 1 else "")
            ax.plot(x, y, marker="o", ms=4, lw=1.1, color=colour(k), ls=["-", "--", ":"][(k // 10) % 3], label=name)
            for j in good:
                v = values[j]
                ax.annotate(fmt(v, 4) if isinstance(v, float) else str(v), (wall[j], abs(err[j])), xytext=(3, 3),
                            textcoords="offset points", fontsize=6.5, color=colour(k))
            k += 1
    if not k:
        raise PlotError(runs[0]["path"], "no row with a non-zero relative error and a positive wall time")
    log_axis(ax, "x")
    log_axis(ax, "y")
    note = f" ({skipped} zero-error reference points not shown)" if skipped else ""
    ax.set(xlabel="wall time (s)", ylabel="|relative error| (–)", title="points labelled with the knob value" + note)
    ax.legend(handles=ax.get_legend_handles_labels()[0] + [proxy("knob value beside each point", linestyle="none",
                                                               marker="o")], fontsize=6.5, ncol=2)
    return save(fig, out, "accuracy")
