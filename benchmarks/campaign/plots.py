"""Figures of a campaign (``waiter plot DIR``), PNG and SVG in ``DIR/plots/``.

- ``factors``: R, T, S and slip against each factor's levels (the paper's Fig. 6 style);
- ``interaction_<a>_x_<b>``: one line per level of b across the levels of a (e.g. d x mu);
- ``compare_<factor>`` for controller, planner and variant factors (solver, cone, planner): R, slip,
  T, the success rate, QP failures and solve/tick latency per level;
- ``latency_<factor>``: the distributions of the tick and per-stage latencies per level, merged
  from every run's histogram (``runs/<id>.json``).

What every figure follows: the metrics of the carried object (R, T, S, slip) are means and standard
deviations over the runs that carried it (``success``), with n, and the runs that did not are
counted on the figure, not averaged in; success rates carry Wilson 95 % intervals; lengths are in
millimetres; up to 16 levels get distinct colours and markers (:data:`COLORS`, :data:`MARKERS`), and
a figure has one legend; a level without data is written on the figure as such.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd

from .analysis import active_factors, load_runs

PAPER_METRICS = {"R": "R (robustness)", "T": "T (tracking error, mm)", "S": "S (smoothness)", "slip_max_m": "slip (mm)"}
SCALE = {"slip_max_m": 1e3, "T": 1e3}
"""Lengths in millimetres."""
CARRIED_ONLY = ("R", "T", "S", "slip_max_m")
"""Metrics of the carried object: averaged over the runs that carried it."""
COMPARE = {
    "R": "R (robustness)", "slip_max_m": "slip (mm)", "T": "T (tracking error, mm)", "success": "success rate (Wilson 95 %)",
    "qp_failures": "QP failures per run", "solve_us.median": "solve median (us)", "tick_us.p99": "tick p99 (us)",
}
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
          "#bcbd22", "#17becf", "#000000", "#aec7e8", "#98df8a", "#ff9896", "#c5b0d5", "#f7b6d2")
"""16 distinguishable colours (the 10 of matplotlib's tab10, black, and 5 light tints), in order."""
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p", "d", "8", "H", "1")
WILSON_Z = 1.959963984540054
"""The standard normal's 97.5 % quantile: two-sided 95 % intervals."""


def wilson_interval(successes: int, n: int, z: float = WILSON_Z) -> tuple[float, float]:
    """The Wilson score interval of a success rate (valid at small n and at 0 or n successes)."""
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def style(i: int) -> dict:
    """Colour and marker of the i-th level (distinct up to 16 levels; beyond, the pairs repeat
    with a dashed line)."""
    return {"color": COLORS[i % len(COLORS)], "marker": MARKERS[i % len(MARKERS)], "linestyle": "-" if i < len(COLORS) else "--"}


def _setup():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, out, name: str, title: str, legend: tuple | None = None) -> list[Path]:
    """Title, one legend for the whole figure (below it), lay out, save (PNG + SVG) and close."""
    import matplotlib.pyplot as plt

    fig.suptitle(title, fontsize=10)
    if legend and legend[0]:
        handles, labels, legend_title = legend
        fig.legend(handles, labels, title=legend_title, loc="lower center", ncol=min(len(labels), 6), fontsize=8,
                   title_fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.01))
        fig.tight_layout(rect=(0, 0.04 + 0.035 * int(np.ceil(len(labels) / 6)), 1, 1))
    else:
        fig.tight_layout()
    paths = _save(fig, out, name)
    plt.close(fig)
    return paths


def _save(fig, out: Path, name: str) -> list[Path]:
    """PNG and SVG of ``fig``, each written beside its target and renamed (no torn figure)."""
    from ..atomic import atomic_open

    paths = []
    for ext in ("png", "svg"):
        p = out / f"{name}.{ext}"
        with atomic_open(p, "wb") as fh:
            fig.savefig(fh, dpi=110, bbox_inches="tight", format=ext)
        paths.append(p)
    return paths


_ORDER: dict[str, list] = {}
"""Per factor, its levels in the campaign file's order (set by :func:`plot_campaign`)."""


def _levels(df: pd.DataFrame, factor: str) -> list:
    """The factor's levels present in the table, in the campaign's own order (the file's order of
    axis levels and variants), else sorted."""
    vals = df[factor].dropna().unique().tolist()
    order = _ORDER.get(factor)
    if order:
        rank = {str(v): i for i, v in enumerate(order)}
        return sorted(vals, key=lambda v: rank.get(str(v), len(rank)))
    try:
        return sorted(vals)
    except TypeError:
        return vals


def _label(factor: str) -> str:
    units = {"object.mass": "object mass (kg)", "object.friction": "friction coefficient mu", "object.side": "object side d (m)"}
    return units.get(factor, factor)


def _values(df: pd.DataFrame, metric: str) -> pd.Series:
    """The metric in plotting units; for a carried-object metric, nan on the runs that did not carry it."""
    v = pd.to_numeric(df[metric], errors="coerce").replace([np.inf, -np.inf], np.nan) * SCALE.get(metric, 1.0)
    if metric in CARRIED_ONLY and "success" in df:
        v = v.where(df["success"].astype(bool))
    return v


def _cell(vals: pd.Series, sel) -> tuple[float, float, int]:
    x = vals[sel].dropna()
    return (float(x.mean()) if len(x) else np.nan, float(x.std()) if len(x) > 1 else 0.0, int(len(x)))


def _failed_note(df: pd.DataFrame, factor: str, levels: list) -> str:
    """'failed (not in the means): level: n, ...' for the levels with runs that did not carry the object."""
    if "success" not in df:
        return ""
    parts = [f"{lv}: {int((~df['success'].astype(bool) & (df[factor] == lv)).sum())}" for lv in levels]
    parts = [p for p in parts if not p.endswith(": 0")]
    return ("runs not carried (left out of the means) - " + ", ".join(parts)) if parts else ""


def plot_factors(df, factors, out, title) -> list[Path]:
    plt = _setup()
    fig, axes = plt.subplots(len(PAPER_METRICS), len(factors), figsize=(3.2 * len(factors), 2.1 * len(PAPER_METRICS)), squeeze=False)
    notes = []
    for j, f in enumerate(factors):
        levels = _levels(df, f)
        x = np.arange(len(levels))
        for i, (m, label) in enumerate(PAPER_METRICS.items()):
            ax = axes[i, j]
            cells = [_cell(_values(df, m), df[f] == lv) for lv in levels]
            ax.errorbar(x, [c[0] for c in cells], yerr=[c[1] for c in cells], capsize=4, **style(0))
            for xi, (mean, _, n) in zip(x, cells):
                ax.annotate("no data" if n == 0 else f"n={n}", (xi, mean if n else 0.5), fontsize=6, ha="center",
                            xytext=(0, 5), textcoords="offset points",
                            xycoords=("data", "data" if n else "axes fraction"))
            ax.set_xticks(x, [str(lv) for lv in levels])
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel(label, fontsize=8)
            if i == len(PAPER_METRICS) - 1:
                ax.set_xlabel(_label(f))
        note = _failed_note(df, f, levels)
        if note:
            notes.append(f"{f.split('.')[-1]}: {note}")
    if notes:
        fig.text(0.5, 0.0, "\n".join(notes), ha="center", va="top", fontsize=7)
    return _finish(fig, out, "factors", f"{title}: mean and standard deviation over the carried runs per factor level")


def plot_interaction(df, a, b, out, title) -> list[Path]:
    plt = _setup()
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 5.6))
    la, lb = _levels(df, a), _levels(df, b)
    x = np.arange(len(la))
    for ax, (m, label) in zip(axes.ravel(), PAPER_METRICS.items()):
        vals = _values(df, m)
        handles = []
        for k, level in enumerate(lb):
            sel = df[b] == level
            cells = [_cell(vals, sel & (df[a] == lv)) for lv in la]
            h = ax.errorbar(x + 0.04 * (k - (len(lb) - 1) / 2), [c[0] for c in cells], yerr=[c[1] for c in cells], capsize=3, **style(k))
            handles.append(h)
        ax.set_xticks(x, [str(v) for v in la])
        ax.set_xlabel(_label(a), fontsize=8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    return _finish(fig, out, f"interaction_{a.split('.')[-1]}_x_{b.split('.')[-1]}",
                   f"{title}: {a} x {b} (mean, standard deviation over the carried runs)",
                   legend=(handles, [str(v) for v in lb], _label(b)))


def plot_compare(df, factor, out, title) -> list[Path]:
    plt = _setup()
    metrics = {k: v for k, v in COMPARE.items() if k in df}
    cols = 3
    rows = int(np.ceil(len(metrics) / cols))
    levels = _levels(df, factor)
    fig, axes = plt.subplots(rows, cols, figsize=(max(9.0, 0.45 * len(levels) * cols), 2.8 * rows), squeeze=False)
    x = np.arange(len(levels))
    colors = [style(i)["color"] for i in range(len(levels))]
    for ax, (m, label) in zip(axes.ravel(), metrics.items()):
        if m == "success":
            ok = df["success"].astype(bool)
            n = [int((df[factor] == lv).sum()) for lv in levels]
            k = [int((ok & (df[factor] == lv)).sum()) for lv in levels]
            mean = [ki / ni if ni else np.nan for ki, ni in zip(k, n)]
            ci = [wilson_interval(ki, ni) for ki, ni in zip(k, n)]
            err = np.array([[m_ - lo for m_, (lo, _) in zip(mean, ci)], [hi - m_ for m_, (_, hi) in zip(mean, ci)]])
            ns = n
        else:
            cells = [_cell(_values(df, m), df[factor] == lv) for lv in levels]
            mean, ns = [c[0] for c in cells], [c[2] for c in cells]
            sd = np.nan_to_num([c[1] for c in cells])
            err = np.array([np.minimum(sd, np.nan_to_num(mean)), sd])  # no whisker below zero (counts, times, lengths)
        # a Wilson bound equal to the rate can come out a rounding error past it: whiskers are >= 0
        ax.bar(x, np.nan_to_num(mean), yerr=np.clip(np.nan_to_num(np.asarray(err, float)), 0.0, None), capsize=3,
               color=colors, alpha=0.85)
        for xi, (mv, n_) in enumerate(zip(mean, ns)):
            ax.annotate("no data" if n_ == 0 or not np.isfinite(mv) else f"n={n_}", (xi, 0), fontsize=6, ha="center",
                        xytext=(0, 2), textcoords="offset points", rotation=90 if len(levels) > 8 else 0)
        ax.set_xticks(x, [str(lv) for lv in levels], rotation=35, ha="right", fontsize=7)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
        if m in ("solve_us.median", "tick_us.p99"):
            ax.set_yscale("log")
    for ax in axes.ravel()[len(metrics):]:
        ax.axis("off")
    note = _failed_note(df, factor, levels)
    if note:
        fig.text(0.5, 0.0, note, ha="center", va="top", fontsize=7, wrap=True)
    return _finish(fig, out, f"compare_{factor.replace('.', '_')}",
                   f"{title}: comparison over {factor} (bars: mean over the carried runs, whiskers: standard deviation)")


def plot_latency(df, factor, directory: Path, out, title) -> list[Path]:
    plt = _setup()
    stages = ("tick", "estimate", "plan", "control", "solve")
    hists: dict = {}
    edges = None
    for _, row in df.iterrows():
        p = directory / "runs" / f"{row['run_id']}.json"
        if not p.is_file():
            continue
        h = json.loads(p.read_text()).get("latency_hist") or {}
        if not h:
            continue
        edges = np.asarray(h["edges_us"])
        acc = hists.setdefault(row[factor], {s: np.zeros(edges.size - 1) for s in stages})
        for s in stages:
            acc[s] += np.asarray(h[s])
    if edges is None:
        return []
    fig, axes = plt.subplots(2, 3, figsize=(10.0, 6.0))
    centers = np.sqrt(edges[1:] * edges[:-1])
    handles, labels = [], []
    levels = _levels(df, factor)
    for k, level in enumerate(levels):
        if level not in hists:
            continue
        for ax, s in zip(axes.ravel(), stages):
            c = hists[level][s]
            (h,) = ax.step(centers, c / max(c.sum(), 1.0), where="mid", color=style(k)["color"],
                           linestyle=style(k)["linestyle"], lw=1.2)
        handles.append(h)
        labels.append(str(level))
    for ax, s in zip(axes.ravel(), stages):
        ax.set_xscale("log")
        ax.set_xlabel(f"{s} time (us)", fontsize=8)
        ax.set_ylabel("fraction of ticks", fontsize=8)
        ax.axvline(1000.0, color="k", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
    missing = [str(lv) for lv in levels if lv not in hists]
    spare = axes.ravel()[-1]
    spare.axis("off")
    if missing:
        spare.text(0.0, 0.5, "no latency data: " + ", ".join(missing), fontsize=8, wrap=True)
    return _finish(fig, out, f"latency_{factor.replace('.', '_')}",
                   f"{title}: latency per tick over every run, by {factor} (dashed: the 1 ms period)",
                   legend=(handles, labels, factor))


def plot_campaign(directory: str | Path) -> tuple[list[Path], list[str]]:
    """Write every figure that the campaign's factors support; return the paths and, when nothing
    could be drawn, why."""
    directory = Path(directory)
    df, info = load_runs(directory)
    out = directory / "plots"
    out.mkdir(exist_ok=True)
    factors = active_factors(df, info)
    _ORDER.clear()
    _ORDER.update({k: list(v) for k, v in info.get("axes", {}).items()})
    if info.get("variants"):
        _ORDER["variant"] = [v.get("label") for v in info["variants"]]
    if not factors:
        return [], [f"nothing to plot in {directory}: no factor takes two or more values in runs.csv ({len(df)} runs)"]
    title = f"campaign {info.get('name', directory.name)}"
    paths: list[Path] = []
    object_factors = [f for f in factors if f.startswith("object.")]
    if object_factors:
        paths += plot_factors(df, object_factors, out, title)
    for a, b in itertools.combinations(object_factors, 2):
        paths += plot_interaction(df, a, b, out, title)
    for f in factors:
        if not f.startswith("object."):
            paths += plot_compare(df, f, out, title)
            paths += plot_latency(df, f, directory, out, title)
    return paths, []
