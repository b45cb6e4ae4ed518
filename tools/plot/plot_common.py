"""Shared pieces of porelab plot: the error type, readers (series CSV, summary.json, HDF5 groups,
constitutive tables), the display of SI column names in engineering units, and figure styling and
saving."""
import csv
import json
import math
import os
import textwrap

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import numpy as np  # noqa: E402

plt.rcParams.update({
    "svg.fonttype": "none",        # keep text as text in the SVG
    "svg.hashsalt": "porelab-plot",  # reproducible SVG ids
    "axes.grid": True,
    "grid.alpha": 0.35,
    "font.size": 9,
    "legend.fontsize": 7.5,
    "legend.framealpha": 0.85,
    "axes.titlesize": 9.5,
    "figure.titlesize": 11,
})

YEAR_S = 365.25 * 86400.0
DPI = 150


class PlotError(Exception):
    """An input the tool cannot use: reported as 'porelab plot: error: <path>: <why>'."""

    def __init__(self, path, why):
        super().__init__(f"{path}: {why}")
        self.path, self.why = path, why


# ---------------------------------------------------------------- readers

class Columns:
    """Named 1-D columns (numeric as float arrays, others as lists of str) with key = value metadata."""

    def __init__(self, source, data, meta=None, name=None):
        self.source, self.data, self.meta = source, dict(data), dict(meta or {})
        self.name = name or os.path.splitext(os.path.basename(source))[0]

    def names(self):
        return list(self.data)

    def __contains__(self, key):
        return key in self.data

    def __getitem__(self, key):
        if key not in self.data:
            raise PlotError(self.source, f"no column '{key}' (has: {', '.join(self.data)})")
        return self.data[key]

    def get(self, key, default=None):
        return self.data.get(key, default)

    def numeric(self, key):
        v = self.get(key)
        return v if isinstance(v, np.ndarray) else None


def _column(values):
    """Float array when every non-empty cell is a number (empty cells -> NaN), else the strings."""
    try:
        return np.array([float(v) if v.strip() else math.nan for v in values], dtype=float)
    except ValueError:
        return [v.strip() for v in values]


def read_csv(path):
    """A CSV with optional leading '# key = value' (or plain '#') lines, a header row, then rows."""
    meta, header, rows = {}, None, []
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for lineno, row in enumerate(csv.reader(f), 1):
                if header is None:
                    if not row or not "".join(row).strip():
                        continue
                    if row[0].lstrip().startswith("#"):
                        text = ",".join(row).lstrip()[1:]
                        if "=" in text:
                            key, value = text.split("=", 1)
                            meta[key.strip()] = value.strip()
                        continue
                    header = [h.strip() for h in row]
                    continue
                if not row or row[0].lstrip().startswith("#"):
                    continue
                if len(row) != len(header):
                    raise PlotError(path, f"line {lineno} has {len(row)} fields, the header {len(header)}")
                rows.append(row)
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise PlotError(path, f"cannot read ({e})") from None
    if header is None:
        raise PlotError(path, "no header row (expects a CSV with a header of column names)")
    cols = {h: _column([r[i] for r in rows]) for i, h in enumerate(header)}
    return Columns(path, cols, meta)


def csv_header(path):
    """The header row of a CSV (skipping '#' lines), or None when the file is not such a CSV."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for row in csv.reader(f):
                if row and "".join(row).strip() and not row[0].lstrip().startswith("#"):
                    return [h.strip() for h in row]
    except (OSError, UnicodeDecodeError, csv.Error):
        return None
    return None


def read_summary(path):
    """summary.json as a dict."""
    try:
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
    except json.JSONDecodeError as e:
        raise PlotError(path, f"damaged summary.json ({e.msg} at line {e.lineno}, column {e.colno})") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PlotError(path, f"cannot read summary.json ({e})") from None
    if not isinstance(s, dict):
        raise PlotError(path, "summary.json is not a JSON object")
    return s


def open_h5(path):
    try:
        return h5py.File(path, "r")
    except (OSError, ValueError) as e:
        raise PlotError(path, f"cannot open as HDF5 ({e})") from None


def attr_text(v):
    return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)


def h5_columns(path, group, name=None):
    """The 1-D datasets of one HDF5 group as Columns; group attributes as metadata."""
    try:
        with open_h5(path) as f:
            g = f[group]
            data = {k: np.asarray(g[k][()], dtype=float) for k in g if hasattr(g[k], "shape") and g[k].ndim == 1}
            meta = {k: attr_text(v) for k, v in g.attrs.items()}
    except (OSError, KeyError, ValueError, TypeError) as e:
        raise PlotError(path, f"cannot read HDF5 group '{group}' ({e})") from None
    return Columns(path, data, meta, name=name or group.rsplit("/", 1)[-1])


def read_tables(path):
    """Constitutive tables of an HDF5 file (tables/<name>/<column>) or of a table CSV."""
    if path.lower().endswith((".h5", ".hdf5")):
        try:
            with open_h5(path) as f:
                names = list(f["tables"]) if "tables" in f else []
        except (OSError, KeyError) as e:
            raise PlotError(path, f"cannot read the 'tables' group ({e})") from None
        if not names:
            raise PlotError(path, "no tables under 'tables/' (expects tables/<name>/<column> datasets)")
        tables = [h5_columns(path, f"tables/{n}", name=n) for n in names]
    else:
        tables = [read_csv(path)]
    for t in tables:
        bad = [c for c in t.names() if not isinstance(t.data[c], np.ndarray)]
        if bad or not t.names():
            raise PlotError(path, f"table '{t.name}' has non-numeric columns {bad}" if bad else "table has no columns")
        if len(t.data[t.names()[0]]) == 0:
            raise PlotError(path, f"table '{t.name}' has no rows")
        t.axis = t.meta.get("axis") or t.names()[0]
        if t.axis not in t:
            raise PlotError(path, f"table '{t.name}': axis column '{t.axis}' is missing")
    return tables


# ---------------------------------------------------------------- units and labels

UNIT_TOKENS = {"1", "Pa", "kPa", "MPa", "GPa", "m", "m2", "m3", "s", "J", "N", "kg", "yr", "percent", "K"}

NAMES = {
    "deviatoric_stress": "deviatoric stress q", "axial_strain": "axial strain εₐ",
    "radial_strain": "radial strain εᵣ", "volumetric_strain": "volumetric strain εᵥ",
    "sigma1": "axial stress σ₁", "sigma3": "confining stress σ₃",
    "sigma_v": "vertical effective stress σ′ᵥ", "effective_stress": "vertical effective stress σ′ᵥ",
    "porosity_eq62": "porosity φ, Eq. 6.2", "porosity": "porosity φ", "k_over_k0": "k/k₀",
    "K0": "K₀ = σₕ/σᵥ", "k0_ratio": "K₀ = σₕ/σᵥ", "D_a": "grain diameter Dₐ",
    "strain_zz": "vertical strain ε_zz", "eps_zz": "vertical strain ε_zz",
    "permeability": "permeability k", "pv_multiplier": "pore-volume multiplier φ/φ₀",
    "trans_multiplier": "transmissibility multiplier", "youngs": "Young's modulus E",
    "poisson": "Poisson's ratio ν", "peak": "peak stress", "BI_p": "brittleness index BIₚ",
    "cement_volume_fraction": "cement volume fraction", "lambda": "bond radius ratio λ",
    "V_diss": "dissolved fraction V_diss", "removed_fraction": "removed fraction",
    "sigma_xx_over_initial": "σ_xx/σ_xx0", "sigma_xx_over_sigma_xx0": "σ_xx/σ_xx0",
    "time": "time", "pressure": "pore pressure p", "compaction": "compaction",
}

STRAIN_LIKE = ("strain", "eps_", "V_diss", "removed_fraction")


def split_unit(column):
    """'deviatoric_stress_Pa' -> ('deviatoric_stress', 'Pa'); 'rate_m3_per_s' -> ('rate', 'm3/s');
    'axial_strain_rate_per_s' -> ('axial_strain_rate', '1/s'); 'porosity' -> ('porosity', '1')."""
    if "_per_" in column:
        left, den = column.rsplit("_per_", 1)
        base, _, num = left.rpartition("_")
        if num in UNIT_TOKENS and base:
            return base, f"{num}/{den}"
        return left, f"1/{den}"
    base, _, unit = column.rpartition("_")
    if base and unit in UNIT_TOKENS:
        return base, unit
    return column, "1"


def display_unit(base, unit, values=None):
    """(display unit, factor from SI) for a quantity; a few units pick a prefix by magnitude."""
    top = 0.0
    if values is not None:
        v = np.abs(np.asarray(values, dtype=float))
        v = v[np.isfinite(v)]
        top = float(v.max()) if v.size else 0.0
    if unit == "Pa":
        if "youngs" in base or "modulus" in base:
            return "GPa", 1e-9
        return ("kPa", 1e-3) if 0 < top < 1e5 else ("MPa", 1e-6)
    if unit in ("kPa", "MPa", "GPa"):
        return "MPa", {"kPa": 1e-3, "MPa": 1.0, "GPa": 1e3}[unit]
    if unit == "1":
        return ("%", 100.0) if any(s in base for s in STRAIN_LIKE) else ("–", 1.0)
    if unit == "percent":
        return "%", 1.0
    if unit == "m":
        if any(s in base for s in ("diameter", "size", "D_a")) or 0 < top < 1e-3:
            return "µm", 1e6
        return ("mm", 1e3) if 0 < top < 0.1 else ("m", 1.0)
    if unit == "m2":
        return "mD", 1.0 / 9.869233e-16
    if unit == "m3/s":
        return "m³/d", 86400.0
    if unit == "m3":
        return "m³", 1.0
    if unit == "s":
        for name, f, lim in (("yr", 1 / YEAR_S, 0.5 * YEAR_S), ("d", 1 / 86400.0, 2 * 86400.0),
                             ("s", 1.0, 1.0), ("ms", 1e3, 1e-3)):
            if top >= lim:
                return name, f
        return "µs", 1e6
    if unit == "J":
        for name, f, lim in (("J", 1.0, 1.0), ("mJ", 1e3, 1e-3), ("µJ", 1e6, 1e-6)):
            if top >= lim:
                return name, f
        return "nJ", 1e9
    return unit, 1.0


def quantity(column, values=None, name=None):
    """(axis label with unit, factor from SI) for a column name with a unit suffix."""
    base, unit = split_unit(column)
    shown, factor = display_unit(base, unit, values)
    return f"{name or NAMES.get(base, base.replace('_', ' '))} ({shown})", factor


def fmt(v, digits=3):
    """A number for labels: 3 significant digits, no trailing zeros."""
    return f"{v:.{digits}g}" if math.isfinite(v) else "–"


# ---------------------------------------------------------------- figures

LINESTYLES = ["-", "--", ":", "-."]


def colour(i):
    return f"C{i % 10}"


def style(run, item, runs):
    """One run: a colour per item, solid lines; several runs: a colour per run, a line style per item."""
    if runs == 1:
        return {"color": colour(item), "linestyle": "-"}
    return {"color": colour(run), "linestyle": LINESTYLES[item % len(LINESTYLES)]}


def curve_label(run_label, item, runs):
    return item if runs == 1 else f"{run_label}: {item}"


def new_figure(nrows, ncols, title, size=(4.6, 3.5)):
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows + 0.5), squeeze=False)
    width_chars = int(11 * size[0] * ncols)  # about 11 characters per inch of figure at the title's size
    fig.suptitle(textwrap.fill(title, width=max(40, width_chars)))
    return fig, list(axes.flat)


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


class _PlainLogFormatter(matplotlib.ticker.LogFormatter):
    """Log-axis tick labels as plain numbers (no mathtext), keeping matplotlib's choice of ticks."""

    def __call__(self, x, pos=None):
        if not super().__call__(x, pos):  # matplotlib leaves this tick unlabelled
            return ""
        if 1e-4 <= abs(x) < 1e6:
            return f"{x:.6g}"
        mantissa, exponent = f"{x:.0e}".split("e")
        power = "10" + str(int(exponent)).translate(SUPERSCRIPT)
        return power if mantissa == "1" else f"{mantissa}×{power}"


def log_axis(ax, which):
    """Log scale on 'x' or 'y' with plain-number tick labels."""
    axis = ax.yaxis if which == "y" else ax.xaxis
    (ax.set_yscale if which == "y" else ax.set_xscale)("log")
    axis.set_major_formatter(_PlainLogFormatter(labelOnlyBase=False))
    axis.set_minor_formatter(_PlainLogFormatter(labelOnlyBase=False, minor_thresholds=(1.2, 0.5)))


def legend(ax, **kw):
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, **kw)


def proxy(label, color="0.25", linestyle="-", marker=None, fill=True):
    """A legend entry not drawn in the axes (a line style or marker key)."""
    return Line2D([], [], color=color, linestyle=linestyle, marker=marker, label=label,
                  markerfacecolor=color if fill else "none")


def save(fig, out_dir, stem, rect=(0, 0, 1, 1)):
    """Writes <stem>.png and <stem>.svg into out_dir, prints each path, returns them."""
    paths = []
    fig.tight_layout(rect=rect)
    for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None})):
        path = os.path.join(out_dir, f"{stem}.{ext}")
        try:
            fig.savefig(path, dpi=DPI, metadata=meta)
        except OSError as e:
            raise PlotError(path, f"cannot write ({e})") from None
        print(path)
        paths.append(path)
    plt.close(fig)
    return paths


def joined_names(runs, limit=70):
    """The runs' distinct names for a figure title."""
    text = ", ".join(dict.fromkeys(r["name"] for r in runs))
    return text if len(text) <= limit else text[: limit - 1] + "…"
