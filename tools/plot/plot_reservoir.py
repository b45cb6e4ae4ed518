"""Figures of reservoir forecasts: rate, pressure, compaction and k/k0 against time; profiles
against position at chosen times; stress transfer (ΔCFS, Δσ_h, λ) against time."""
import math
import os

import numpy as np

from plot_common import (YEAR_S, PlotError, colour, curve_label, fmt, h5_columns, joined_names, legend,
                         log_axis, new_figure, open_h5, proxy, quantity, read_csv, save, split_unit, style)


def reservoir_label(run):
    return run["name"]


def forecast_series(run):
    """The forecast's time series: forecast.csv, else forecast.h5 series/."""
    path = os.path.join(run["path"], "forecast.csv")
    if os.path.isfile(path):
        return read_csv(path)
    h5 = os.path.join(run["path"], "forecast.h5")
    return h5_columns(h5, "series") if run.get("h5_series") else None


def forecast_profiles(run):
    """(times s, positions m, {column: times x cells}) from forecast.h5 profiles/ or profiles.csv, or None."""
    h5 = os.path.join(run["path"], "forecast.h5")
    if run.get("h5_profiles"):
        try:
            with open_h5(h5) as f:
                g = f["profiles"]
                fields = {k: np.asarray(g[k][()], dtype=float) for k in g if g[k].ndim == 2}
                pos = np.asarray(g["position_m"][()], dtype=float)
                times = np.asarray(g["time_s"][()] if "time_s" in g else f["series/time_s"][()], dtype=float)
        except (OSError, KeyError, ValueError) as e:
            raise PlotError(h5, f"cannot read profiles/ ({e})") from None
        if any(v.shape != (len(times), len(pos)) for v in fields.values()):
            raise PlotError(h5, "profiles/ datasets are not (times x cells) of series/time_s and position_m")
        return times, pos, fields
    path = os.path.join(run["path"], "profiles.csv")
    if not os.path.isfile(path):
        return None
    p = read_csv(path)
    times = np.unique(p["time_s"])
    first = p["time_s"] == times[0]
    pos, n = p["position_m"][first], int(first.sum())
    if len(p["time_s"]) != n * len(times):
        raise PlotError(path, "rows are not the same cells at every time")
    skip = {"time_s", "cell_1", "position_m"}
    fields = {c: np.asarray(p[c]).reshape(len(times), n) for c in p.names() if c not in skip and p.numeric(c) is not None}
    return times, pos, fields


def stress_transfer(run):
    path = os.path.join(run["path"], "stress_transfer.csv")
    if os.path.isfile(path):
        return read_csv(path)
    if run.get("h5_stress_transfer"):
        return h5_columns(os.path.join(run["path"], "forecast.h5"), "stress_transfer")
    return None


def _time_yr(cols):
    return cols["time_yr"] if "time_yr" in cols else cols["time_s"] / YEAR_S


def plot_forecast(runs, out, times_yr=None):
    """Reads and checks every input first, then writes the figures that the inputs allow."""
    def present(reader):
        return [(r, v) for r, v in ((r, reader(r)) for r in runs) if v is not None]
    series, profiles, transfer = present(forecast_series), present(forecast_profiles), present(stress_transfer)
    if times_yr is not None and not profiles:
        raise PlotError(runs[0]["path"], "--times: no profiles here (looks for forecast.h5 profiles/ or profiles.csv)")
    picks = [pick_times(p[0], times_yr, r["path"]) for r, p in profiles]
    paths = _plot_series(series, out) if series else []
    if profiles:
        paths += _plot_profiles(profiles, picks, out)
    if transfer:
        paths += _plot_stress_transfer(transfer, out)
    return paths


def _plot_series(series, out):
    fig, (ar, ap, ac, ak) = new_figure(2, 2, f"Reservoir forecast — {joined_names([r for r, _ in series])}")
    ab = ar.twinx()
    ab.grid(False)
    n = len(series)
    panels = [(ar, [("rate_m3_per_s", "rate")], "rate (m³/d)", 86400.0),
              (ab, [("bhp_Pa", "bottom-hole pressure")], "bottom-hole pressure (MPa)", 1e-6),
              (ap, [("mean_pressure_Pa", "mean pressure"), ("well_cell_pressure_Pa", "well-cell pressure")],
               "pressure (MPa)", 1e-6),
              (ac, [("compaction_mean_m", "mean compaction"), ("compaction_max_m", "max compaction"),
                    ("subsidence_m", "subsidence")], "compaction, subsidence (m)", 1.0),
              (ak, [("k_over_k0_well_1", "well cell"), ("k_over_k0_mean_1", "mean")], "k/k₀ (–)", 1.0)]
    for i, (run, s) in enumerate(series):
        t = _time_yr(s)
        for p, (ax, cols, ylabel, f) in enumerate(panels):
            for k, (col, name) in enumerate(cols):
                if col in s and s.numeric(col) is not None:
                    st = style(i, k + (p == 1), n)  # the BHP curve differs from the rate curve
                    ax.plot(t, s[col] * f, lw=1.3, **st, label=curve_label(run["label"], name, n))
            ax.set_ylabel(ylabel)
        switch = run["summary"].get("switch_to_pressure_limit_s")
        if isinstance(switch, (int, float)) and math.isfinite(switch):
            ar.axvline(switch / YEAR_S, color=colour(i) if n > 1 else "0.4", lw=0.8, ls=":",
                       label=curve_label(run["label"], "BHP limit reached", n))
    for ax in (ar, ap, ac, ak):
        ax.set_xlabel("time (yr)")
    ar.set_title("well rate and bottom-hole pressure")
    ap.set_title("pressure")
    ac.set_title("compaction and subsidence")
    ak.set_title("permeability")
    h1, l1 = ar.get_legend_handles_labels()
    h2, l2 = ab.get_legend_handles_labels()
    ar.legend(h1 + h2, l1 + l2, loc="center right")
    for ax in (ap, ac, ak):
        legend(ax)
    return save(fig, out, "forecast_series")


PROFILE_PANELS = [("pressure", "pore pressure p", "pressure"),
                  ("effective_stress", "vertical effective stress σ′ᵥ", "effective stress"),
                  ("porosity", "porosity φ", "porosity"), ("k_over_k0", "k/k₀", "permeability"),
                  ("compaction", "compaction", "compaction")]
# drawn where the forecast has them (transport, dissolution, load-path memory)
OPTIONAL_PANELS = [("max_effective_stress", "largest past σ′ᵥ", "load-path memory"),
                   ("concentration", "injected brine fraction c", "injected brine"),
                   ("lambda", "bond radius ratio λ", "dissolution")]


def pick_times(times, times_yr, source):
    """Indices of the profile times: the requested years (nearest output), or first, three between, last."""
    if times_yr is None:
        return sorted(set(np.linspace(0, len(times) - 1, min(len(times), 5)).round().astype(int)))
    step = float(np.median(np.diff(times))) if len(times) > 1 else 0.0
    out = []
    for y in times_yr:
        j = int(np.argmin(np.abs(times - y * YEAR_S)))
        if abs(times[j] - y * YEAR_S) > max(step, 1.0):
            raise PlotError(source, f"--times {fmt(y)}: the profiles run from {fmt(times[0] / YEAR_S)} to "
                                    f"{fmt(times[-1] / YEAR_S)} yr")
        out.append(j)
    return sorted(set(out))


def _plot_profiles(profiles, picks, out):
    bases = {split_unit(c)[0] for _, (_, _, fields) in profiles for c in fields}
    # the memory panel only where a cell has unloaded (else it repeats the effective stress)
    unloaded = any("max_effective_stress_Pa" in f and "effective_stress_Pa" in f and
                   np.any(f["max_effective_stress_Pa"] > f["effective_stress_Pa"] + 1e3) for _, (_, _, f) in profiles)
    panels = PROFILE_PANELS + [p for p in OPTIONAL_PANELS if p[0] in bases and (p[0] != "max_effective_stress" or unloaded)]
    ncols = max(3, math.ceil((len(panels) + 1) / 2))
    fig, axes = new_figure(2, ncols, f"Reservoir profiles — {joined_names([r for r, _ in profiles])}")
    n = len(profiles)
    for i, (run, (times, pos, fields)) in enumerate(profiles):
        by_base = {split_unit(c)[0]: c for c in fields}
        radial = run["summary"].get("geometry") == "radial"
        for ax, (base, name, title) in zip(axes, panels):
            col = by_base.get(base)
            if col is None:
                continue
            label, f = quantity(col, fields[col], name=name)
            for k, j in enumerate(picks[i]):
                ax.plot(pos, fields[col][j] * f, color=colour(k), ls=["-", "--", ":", "-."][i % 4], lw=1.2,
                        label=f"t = {fmt(times[j] / YEAR_S)} yr" if i == 0 else None)
            ax.set(xlabel="radius r (m)" if radial else "position x (m)", ylabel=label, title=title)
            if radial and pos.min() > 0:
                log_axis(ax, "x")
    for ax in axes[len(panels):]:
        ax.axis("off")
    handles, labels = axes[0].get_legend_handles_labels()
    if n > 1:
        handles += [proxy(r["label"], linestyle=["-", "--", ":", "-."][i % 4]) for i, (r, _) in enumerate(profiles)]
        labels += [r["label"] for r, _ in profiles]
    axes[0].legend(handles, labels)
    return save(fig, out, "forecast_profiles")


def _plot_stress_transfer(transfer, out):
    fig, (ad, ah) = new_figure(1, 2, f"Stress transfer — {joined_names([r for r, _ in transfer])}", size=(5.4, 3.8))
    al = ad.twinx()
    al.grid(False)
    n = len(transfer)
    for i, (run, st) in enumerate(transfer):
        t = _time_yr(st)
        layers = [c[: -len("_dcfs_Pa")] for c in st.names() if c.endswith("_dcfs_Pa")]
        if not layers:
            raise PlotError(st.source, "no <layer>_dcfs_Pa columns (expects caprock_dcfs_Pa, ...)")
        for k, layer in enumerate(layers):
            ad.plot(t, st[f"{layer}_dcfs_Pa"] * 1e-6, lw=1.3, **style(i, k, n), label=curve_label(run["label"], layer, n))
            # a column coupled to the depletion: each cause alone
            for cause, ls in (("pressure", "--"), ("dissolution", ":")):
                col = f"{layer}_dcfs_{cause}_Pa"
                if col in st and n == 1:
                    ad.plot(t, st[col] * 1e-6, lw=1.0, color=colour(k), ls=ls, label=f"{layer}, {cause} alone")
            if f"{layer}_dsigma_h_Pa" in st:
                ah.plot(t, st[f"{layer}_dsigma_h_Pa"] * 1e-6, lw=1.3, **style(i, k, n),
                        label=curve_label(run["label"], layer, n))
        if "lambda_1" in st:
            al.plot(t, st["lambda_1"], color="0.3" if n == 1 else colour(i), ls=(0, (1, 1.5)), lw=1.2,
                    label=curve_label(run["label"], "λ (right axis)", n))
        threshold = (run["summary"].get("stress_transfer") or {}).get("threshold_Pa")
        if isinstance(threshold, (int, float)) and i == 0:
            ad.axhline(threshold * 1e-6, color="0.5", lw=0.9, ls="--", label=f"threshold {fmt(threshold * 1e-6)} MPa")
    ad.set(xlabel="time (yr)", ylabel="Coulomb stress change ΔCFS (MPa)", title="ΔCFS per layer")
    al.set_ylabel("bond radius ratio λ (–)")
    ah.set(xlabel="time (yr)", ylabel="horizontal stress change Δσₕ (MPa)", title="Δσₕ per layer")
    h1, l1 = ad.get_legend_handles_labels()
    h2, l2 = al.get_legend_handles_labels()
    ad.legend(h1 + h2, l1 + l2, loc="best")
    legend(ah)
    return save(fig, out, "stress_transfer")

