"""Figures of porescale runs: triaxial / UCS, oedometer (uniaxial strain), stressed dissolution,
and runs without a lab test (energies and wall stresses)."""
import math
import os
import re

import numpy as np

from plot_common import (PlotError, colour, csv_header, curve_label, fmt, joined_names, legend, log_axis,
                         new_figure, open_h5, proxy, quantity, read_csv, save, split_unit, style)

MPA = {"Pa": 1e-6, "kPa": 1e-3, "MPa": 1.0, "GPa": 1e3}


def stage_names(run):
    """The test stage name of each series row (stage column indexes summary test.stages), or None."""
    s, test = run["series"], run["summary"].get("test") or {}
    stages = [st.get("name", "") for st in test.get("stages", []) if isinstance(st, dict)]
    col = s.numeric("test_stage_1") if "test_stage_1" in s else s.numeric("stage_1")
    if col is None or not stages:
        return None
    idx = np.clip(np.nan_to_num(col, nan=0.0).astype(int), 0, len(stages) - 1)  # past the last: done
    return np.array(stages, dtype=object)[idx]


def need(run, *columns):
    missing = [c for c in columns if c not in run["series"]]
    if missing:
        raise PlotError(os.path.join(run["path"], "series.csv"), f"missing columns {', '.join(missing)}")


# ---------------------------------------------------------------- triaxial

def triaxial_label(run):
    s3 = (run["summary"].get("test") or {}).get("confining_stress_Pa") or 0.0
    return "UCS" if abs(s3) < 1.0 else f"σ₃ = {fmt(s3 * 1e-6)} MPa"


def tangent_point(x, y, level, x_peak):
    """Where the rising curve y(x) first reaches level before x_peak (linear between samples)."""
    hit = np.nonzero((x <= x_peak) & (y >= level))[0]
    if not hit.size:
        return None
    i = hit[0]
    if i == 0 or y[i] == y[i - 1]:
        return float(x[i]), float(y[i])
    f = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(x[i - 1] + f * (x[i] - x[i - 1])), float(level)


def read_reference(path):
    """('curve', label, strain %, q MPa) or ('targets', Columns) from a --reference CSV."""
    if not os.path.isfile(path):
        raise PlotError(path, "no such reference file")
    header = csv_header(path)
    if not header:
        raise PlotError(path, "cannot read the reference (expects a CSV: a curve with axial_strain_<unit>,"
                              "deviatoric_stress_<unit> columns, or targets with a confining_MPa column)")
    cols = read_csv(path)
    if any(h.startswith("confining") for h in header):
        return ("targets", cols)
    xs = [h for h in header if "strain" in h] or header[:1]
    ys = [h for h in header if "stress" in h or h.startswith("q_")] or header[1:2]
    if not ys or xs[0] == ys[0]:
        raise PlotError(path, "a reference curve needs a strain column and a deviatoric stress column")
    (xb, xu), (_, yu) = split_unit(xs[0]), split_unit(ys[0])
    if xu not in ("1", "percent") or yu not in MPA or xb == xs[0]:
        raise PlotError(path, f"columns '{xs[0]}', '{ys[0]}' need unit suffixes: strain _1 or _percent, "
                              "stress _Pa, _kPa, _MPa or _GPa")
    x, y = cols[xs[0]], cols[ys[0]]
    if not isinstance(x, np.ndarray) or not isinstance(y, np.ndarray):
        raise PlotError(path, "reference curve columns must be numbers")
    label = cols.meta.get("label") or os.path.splitext(os.path.basename(path))[0]
    return ("curve", label, x * (100.0 if xu == "1" else 1.0), y * MPA[yu])


TARGET_SOURCES = {"exp": ("experiment", ":"), "dem_seed": ("seed DEM", "--")}


def target_values(targets, s3_pa):
    """{source: {'peak': MPa, 'youngs': GPa}} from the targets row within 1 % of the confining stress."""
    conf = next(h for h in targets.names() if h.startswith("confining"))
    _, unit = split_unit(conf)
    c = targets[conf] * MPA.get(unit, 1.0)
    s3 = s3_pa * 1e-6
    rows = np.nonzero(np.abs(c - s3) <= 0.01 * abs(s3) + 1e-6)[0]
    if not rows.size:
        return None
    out = {}
    for name in targets.names():
        m = re.match(r"(peak|youngs)_(Pa|kPa|MPa|GPa)_(.+)$", name)
        v = targets.numeric(name)
        if m and v is not None and math.isfinite(v[rows[0]]):
            scale = MPA[m.group(2)] * (1e-3 if m.group(1) == "youngs" else 1.0)  # E in GPa, peak in MPa
            out.setdefault(m.group(3), {})[m.group(1)] = v[rows[0]] * scale
    return out


def plot_triaxial(runs, out, references):
    fig, (aq, ae, ac) = new_figure(1, 3, f"Triaxial test — {joined_names(runs)}", size=(4.8, 4.6))
    refs = [read_reference(p) for p in references]
    tangents, emax = [], 0.0
    for i, run in enumerate(runs):
        need(run, "axial_strain_1", "deviatoric_stress_Pa", "radial_strain_1", "volumetric_strain_1")
        s, t, c = run["series"], run["summary"].get("test") or {}, colour(i)
        names = stage_names(run)
        rows = names == "shear" if names is not None and (names == "shear").any() else np.isfinite(s["axial_strain_1"])
        ea, q = s["axial_strain_1"][rows] * 100, s["deviatoric_stress_Pa"][rows] * 1e-6
        er, ev = s["radial_strain_1"][rows] * 100, s["volumetric_strain_1"][rows] * 100
        if not np.any(er) and "radial_strain_particles_1" in s:  # no membrane (UCS): the particles' ring strain
            er = s["radial_strain_particles_1"][rows] * 100
        emax = max(emax, float(np.nanmax(ea)))
        aq.plot(ea, q, color=c, lw=1.4, label=run["label"])
        ae.plot(ea, ev, color=c, lw=1.2)
        ae.plot(ea, er, color=c, lw=1.2, ls="--")
        cracks = [("broken_tensile_1", "bonds_broken_tensile_1"), ("broken_shear_1", "bonds_broken_shear_1"),
                  ("broken_mixed_1", "bonds_broken_both_1")]
        for (col, alt), ls in zip(cracks, ("-", "--", ":")):
            v = s.numeric(col) if col in s else s.numeric(alt)
            if v is not None:
                ac.plot(ea, v[rows], color=c, ls=ls, lw=1.2)
        peak, e_peak, E, nu = (t.get(k) for k in ("peak_Pa", "strain_at_peak", "youngs_Pa", "poisson"))
        x0 = 0.0
        if peak and e_peak is not None:
            P, Ep = peak * 1e-6, e_peak * 100
            aq.plot(Ep, P, marker="^", color=c, mec="k", mew=0.6, ms=7, ls="none")
            aq.annotate(f"peak {fmt(P)} MPa", (Ep, P), xytext=(5, 4), textcoords="offset points", color=c, fontsize=7.5)
            pt = tangent_point(ea, q, 0.4 * P, Ep)
            if E and pt:
                slope, (x40, q40) = E * 1e-8, pt  # MPa per % strain
                x0 = x40 - q40 / slope
                aq.plot([x0, x40 + (0.85 * P - q40) / slope], [0, 0.85 * P], color=c, lw=0.9, ls="-.")
                aq.annotate(f"E = {fmt(E * 1e-9)} GPa", (x40, q40), xytext=(0.5, 0.3 - 0.07 * i), color=c, fontsize=7.5,
                            textcoords="axes fraction", arrowprops={"arrowstyle": "-", "color": c, "lw": 0.6})
                if nu is not None:
                    r40 = float(er[np.argmin(np.abs(ea - x40))])
                    xs = np.array([max(0.0, x40 - 0.4 * Ep), x40 + 0.4 * Ep])
                    ae.plot(xs, r40 - nu * (xs - x40), color=c, lw=0.9, ls="-.")
                    ae.annotate(f"ν = {fmt(nu)}", (x40, r40), xytext=(0.12, 0.5 - 0.07 * i), color=c, fontsize=7.5,
                                textcoords="axes fraction", arrowprops={"arrowstyle": "-", "color": c, "lw": 0.6})
        res, e_res = t.get("residual_Pa"), t.get("strain_at_residual")
        if res and e_res is not None:
            aq.plot(e_res * 100, res * 1e-6, marker="v", color=c, mec="k", mew=0.6, ms=7, ls="none")
            aq.annotate(f"residual {fmt(res * 1e-6)} MPa", (e_res * 100, res * 1e-6), xytext=(5, 4),
                        textcoords="offset points", color=c, fontsize=7.5)
        tangents.append(x0)
    extra = [proxy("peak", marker="^", linestyle="none"), proxy("residual", marker="v", linestyle="none"),
             proxy("E tangent at 40 % of peak", linestyle="-.")]
    for k, ref in enumerate(refs):
        if ref[0] == "curve":
            aq.plot(ref[2], ref[3], color=colour(len(runs) + k), ls="--", lw=1.2, label=ref[1])
            continue
        shown = set()
        for i, run in enumerate(runs):
            t = run["summary"].get("test") or {}
            values = target_values(ref[1], t.get("confining_stress_Pa") or 0.0)
            base = f"reference: {run['label']}:"
            if values is None:
                print(f"{base} no row of {os.path.basename(ref[1].source)} within 1 % of this confining stress")
                continue
            Ep, w, c = (t.get("strain_at_peak") or 0.0) * 100, 0.05 * emax, colour(i)
            parts = [f"peak {fmt((t.get('peak_Pa') or math.nan) * 1e-6)} MPa (ours)"]
            eparts = [f"E {fmt((t.get('youngs_Pa') or math.nan) * 1e-9)} GPa (ours)"]
            for src, v in values.items():
                name, ls = TARGET_SOURCES.get(src, (src.replace("_", " "), (0, (5, 2, 1, 2))))
                shown.add((name, ls))
                if "peak" in v:
                    aq.plot([Ep - w, Ep + w], [v["peak"]] * 2, color=c, ls=ls, lw=1.6)
                    parts.append(f"{fmt(v['peak'])} MPa ({name})")
                if "youngs" in v:
                    top = 0.6 * v.get("peak", (t.get("peak_Pa") or 0.0) * 1e-6)
                    aq.plot([tangents[i], tangents[i] + top / (v["youngs"] * 10)], [0, top], color=c, ls=ls, lw=1.0)
                    eparts.append(f"{fmt(v['youngs'])} GPa ({name})")
            print(f"{base} {' vs '.join(parts)}; {' vs '.join(eparts)}")
        extra += [proxy(name, linestyle=ls) for name, ls in sorted(shown, key=lambda x: x[0])]
    handles, labels = aq.get_legend_handles_labels()
    aq.legend(handles + extra, labels + [h.get_label() for h in extra], loc="upper center", ncol=2,
              bbox_to_anchor=(0.5, -0.14))
    aq.set(xlabel="axial strain εₐ (%)", ylabel="deviatoric stress q (MPa)", title="stress–strain (shear stage)")
    ae.legend(handles=[proxy("volumetric εᵥ"), proxy("radial εᵣ", linestyle="--"),
                       proxy("ν tangent at 40 % of peak", linestyle="-.")], loc="upper center", bbox_to_anchor=(0.5, -0.14))
    ae.set(xlabel="axial strain εₐ (%)", ylabel="strain εᵥ, εᵣ (%)", title="volumetric and radial strain (compression +)")
    ac.legend(handles=[proxy("tensile"), proxy("shear", linestyle="--"), proxy("mixed (both)", linestyle=":")],
              loc="upper center", bbox_to_anchor=(0.5, -0.14))
    ac.set(xlabel="axial strain εₐ (%)", ylabel="broken bonds (count)", title="cumulative cracks by mode")
    return save(fig, out, "triaxial")


# ---------------------------------------------------------------- oedometer

def oedometer_label(run):
    return run["name"]


def fragment_frames(run):
    """Size distributions of the frames of run.h5 that hold bonds: dicts of time, sizes (m), passing (%)."""
    path = os.path.join(run["path"], "run.h5")
    if not os.path.isfile(path):
        return []
    frames = []
    try:
        with open_h5(path) as f:
            group = f.get("frames") or {}
            for key in sorted(group):
                b = group[key].get("bonds")
                if b is None or "fragment_size_classes" not in b or b["fragment_size_classes"].shape[0] == 0:
                    continue
                frames.append({"time": float(group[key].attrs.get("time_s", math.nan)),
                               "sizes": np.asarray(b["fragment_size_classes"][()], dtype=float),
                               "passing": np.asarray(b["fragment_volume_percent_passing"][()], dtype=float),
                               "dh": float(b.attrs.get("fragment_harmonic_mean_diameter_m", math.nan))})
    except (OSError, KeyError, ValueError, AttributeError) as e:
        raise PlotError(path, f"cannot read the frames' fragment distributions ({e})") from None
    return frames


def branch_masks(run):
    names = stage_names(run)
    n = len(run["series"]["sigma_v_Pa"])
    if names is None:
        return np.ones(n, bool), np.zeros(n, bool)
    unload = np.array(["unload" in x for x in names])
    return np.array(["load" in x for x in names]) & ~unload, unload


def plot_oedometer(runs, out):
    fig, axes = new_figure(2, 2, f"Oedometer (uniaxial strain) — {joined_names(runs)}")
    panels = [("porosity_eq62_1", False), ("k_over_k0_1", True), ("K0_1", False), ("D_a_m", False)]
    for i, run in enumerate(runs):
        need(run, "sigma_v_Pa")
        s, t, c = run["series"], run["summary"].get("test") or {}, colour(i)
        x = s["sigma_v_Pa"] * 1e-6
        load, unload = branch_masks(run)
        for ax, (col, log) in zip(axes, panels):
            if col not in s:
                continue
            label, f = quantity(col, s[col])
            y = s[col] * f
            ax.plot(x[load], y[load], color=c, lw=1.2, label=run["label"] if len(runs) > 1 else None)
            ax.plot(x[unload], y[unload], color=c, lw=1.2, ls="--")
            for key, marker, fill in (("load_points", "o", True), ("unload_points", "s", False)):
                pts = [p for p in t.get(key, []) if isinstance(p, dict) and col in p and "sigma_v_Pa" in p]
                ax.plot([p["sigma_v_Pa"] * 1e-6 for p in pts], [p[col] * f for p in pts], ls="none", marker=marker,
                        color=c, mfc=c if fill else "none", ms=5)
            ax.set(xlabel="vertical effective stress σ′ᵥ (MPa)", ylabel=label)
            if log:
                log_axis(ax, "y")
    handles, labels = axes[0].get_legend_handles_labels()
    keys = [proxy("loading"), proxy("recorded, loading", marker="o", linestyle="none")]
    if any(branch_masks(run)[1].any() for run in runs):  # the unloading entries only where a run unloads
        keys[1:1] = [proxy("unloading", linestyle="--")]
        keys.append(proxy("recorded, unloading", marker="s", linestyle="none", fill=False))
    axes[0].legend(handles + keys, labels + [k.get_label() for k in keys])
    for ax in axes[1:]:
        legend(ax)
    paths = save(fig, out, "oedometer")

    frames = [(run, fragment_frames(run)) for run in runs]
    frames = [(run, fr) for run, fr in frames if fr]
    if not frames:
        return paths
    fig, axes = new_figure(1, len(frames), f"Fragment size distribution — {joined_names(runs)}", size=(5.2, 3.8))
    for ax, (run, fr) in zip(axes, frames):
        s = run["series"]
        load, unload = branch_masks(run)
        pick = sorted(set(np.linspace(0, len(fr) - 1, min(len(fr), 5)).round().astype(int)))
        for k, j in enumerate(pick):
            tf = fr[j]["time"]
            sv = float(np.interp(tf, s["time_s"], np.nan_to_num(s["sigma_v_Pa"]))) * 1e-6
            row = int(np.argmin(np.abs(s["time_s"] - tf)))
            branch = " unloading" if unload[row] else ""
            dh = f", Dₕ = {fmt(fr[j]['dh'] * 1e6)} µm" if math.isfinite(fr[j]["dh"]) else ""
            ax.plot(fr[j]["sizes"] * 1e6, fr[j]["passing"], marker=".", ms=3, color=colour(k), drawstyle="steps-post",
                    label=f"σ′ᵥ = {fmt(round(sv, 3))} MPa{branch}{dh}")
        log_axis(ax, "x")
        ax.set(xlabel="fragment size (µm)", ylabel="volume percent passing (%)", ylim=(0, 102),
               title=run["label"] if len(frames) > 1 else "by volume, per frame")
        legend(ax, loc="upper left")
    return paths + save(fig, out, "oedometer_fragments")


# ---------------------------------------------------------------- stressed dissolution

def dissolution_label(run):
    t = run["summary"].get("test") or {}
    sz = t.get("stress_Pa") or ((t.get("points") or [{}])[0].get("sigma_zz_Pa"))
    return f"σ_zz = {fmt(sz * 1e-6)} MPa" if sz else run["name"]


def plot_dissolution(runs, out):
    modes = ["lambda_1" if "lambda_1" in r["series"] else "V_diss_1" for r in runs]
    for r, m in zip(runs, modes):
        if m != modes[0]:
            raise PlotError(r["path"], f"dissolves by {m[:-2]}, {runs[0]['path']} by {modes[0][:-2]}: "
                                       "they cannot share an axis")
    xc = modes[0]
    fig, (a1, a2) = new_figure(1, 2, f"Stressed dissolution — {joined_names(runs)}")
    xlabel, fx = quantity(xc)
    for i, run in enumerate(runs):
        need(run, xc, "eps_zz_1", "sigma_xx_over_sigma_xx0_1")
        s, t, c = run["series"], run["summary"].get("test") or {}, colour(i)
        rows = np.isfinite(s[xc])
        x = s[xc][rows] * fx
        a1.plot(x, s["eps_zz_1"][rows] * 100, color=c, lw=1.2, label=run["label"])
        a2.plot(x, s["sigma_xx_over_sigma_xx0_1"][rows], color=c, lw=1.2, label=f"{run['label']}: σ_xx/σ_xx0")
        if "sigma_yy_over_sigma_yy0_1" in s:
            a2.plot(x, s["sigma_yy_over_sigma_yy0_1"][rows], color=c, lw=1.0, ls="--",
                    label=f"{run['label']}: σ_yy/σ_yy0")
        pts = [p for p in t.get("points", []) if isinstance(p, dict) and xc in p]
        a1.plot([p[xc] * fx for p in pts], [p.get("eps_zz_1", math.nan) * 100 for p in pts], "o", color=c, ms=5)
        a2.plot([p[xc] * fx for p in pts], [p.get("sigma_xx_over_sigma_xx0_1", math.nan) for p in pts], "o",
                color=c, ms=5)
    for ax in (a1, a2):
        ax.set_xlabel(xlabel)
        if xc == "lambda_1":
            ax.invert_xaxis()  # dissolution proceeds to the right
    a1.set(ylabel="vertical strain ε_zz (%)", title="compaction at constant σ_zz")
    a2.set(ylabel="horizontal stress ratio σ/σ₀ (–)", title="relaxation of the horizontal stress")
    handles, labels = a1.get_legend_handles_labels()
    a1.legend(handles + [proxy("equilibrated point", marker="o", linestyle="none")], labels + ["equilibrated point"])
    legend(a2)
    return save(fig, out, "dissolution")


# ---------------------------------------------------------------- runs without a lab test

def run_label(run):
    return run["name"]


def plot_run(runs, out):
    fig, (ae, aw) = new_figure(1, 2, f"Run — {joined_names(runs)}")
    tmax = max(float(np.nanmax(r["series"]["time_s"])) for r in runs)
    tlabel, tf = quantity("time_s", [tmax])
    energies = [[c for c in r["series"].names() if c.endswith("_energy_J")] for r in runs]
    emax = max([float(np.nanmax(r["series"][c])) for r, cs in zip(runs, energies) for c in cs] or [1.0])
    elabel, ef = quantity("energy_J", [emax], name="energy")
    slabel, sf = None, 1.0
    for i, run in enumerate(runs):
        need(run, "time_s")
        s = run["series"]
        t = s["time_s"] * tf
        for k, col in enumerate(energies[i]):
            y = s[col]
            keep = y > 0
            ae.plot(t[keep], y[keep] * ef, lw=1.1, **style(i, k, len(runs)),
                    label=curve_label(run["label"], col[: -len("_energy_J")].replace("_", " "), len(runs)))
        walls = [c for c in s.names() if c.startswith("wall_") and c.endswith("_stress_Pa")]
        if walls and slabel is None:
            slabel, sf = quantity("stress_Pa", np.concatenate([s[c] for c in walls]), name="wall stress")
        for k, col in enumerate(walls):
            aw.plot(t, s[col] * sf, lw=1.1, **style(i, k, len(runs)),
                    label=curve_label(run["label"], col[5: -len("_stress_Pa")], len(runs)))
    log_axis(ae, "y")
    ae.set(xlabel=tlabel, ylabel=elabel, title="energies (positive values, log scale)")
    aw.set(xlabel=tlabel, ylabel=slabel or "wall stress (MPa)", title="wall stresses")
    legend(ae)
    legend(aw, ncol=2 if len(aw.lines) > 6 else 1)
    return save(fig, out, "energy_walls")
