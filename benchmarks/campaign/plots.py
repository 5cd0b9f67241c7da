"""Figures of a campaign (``waiter plot DIR``), PNG and SVG in ``DIR/plots/``.

- ``factors``: mean and standard deviation of R, T, S and slip against each factor's levels (the
  paper's Fig. 6 style);
- ``interaction_<a>_x_<b>``: one line per level of b across the levels of a (e.g. d x mu);
- ``compare_<factor>`` for controller, planner and variant factors (solver, cone, planner): R, slip,
  T, success rate, QP failures and solve/tick latency per level;
- ``latency_<factor>``: the distributions of the tick and per-stage latencies per level, merged
  from every run's histogram (``runs/<id>.json``).
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd

from .analysis import active_factors, load_runs

PAPER_METRICS = {"R": "R (robustness)", "T": "T (tracking error, m)", "S": "S (smoothness)", "slip_max_m": "slip (mm)"}
SCALE = {"slip_max_m": 1e3}
COMPARE = {
    "R": "R (robustness)", "slip_max_m": "slip (mm)", "T": "T (tracking error, m)", "success": "success rate",
    "qp_failures": "QP failures per run", "solve_us.median": "solve median (us)", "tick_us.p99": "tick p99 (us)",
}


def _setup():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, out, name: str, title: str) -> list[Path]:
    """Title, lay out, save (PNG + SVG) and close a figure; its paths."""
    import matplotlib.pyplot as plt

    fig.suptitle(title)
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
            fig.savefig(fh, dpi=130, bbox_inches="tight", format=ext)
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
    v = pd.to_numeric(df[metric], errors="coerce").replace([np.inf, -np.inf], np.nan)
    return v * SCALE.get(metric, 1.0)


def plot_factors(df, factors, out, title) -> list[Path]:
    plt = _setup()
    fig, axes = plt.subplots(len(PAPER_METRICS), len(factors), figsize=(3.6 * len(factors), 2.4 * len(PAPER_METRICS)), squeeze=False)
    for j, f in enumerate(factors):
        levels = _levels(df, f)
        x = np.arange(len(levels))
        for i, (m, label) in enumerate(PAPER_METRICS.items()):
            ax = axes[i, j]
            vals = _values(df, m)
            mean = [vals[df[f] == lv].mean() for lv in levels]
            std = [vals[df[f] == lv].std() for lv in levels]
            ax.errorbar(x, mean, yerr=std, fmt="o-", capsize=4)
            ax.set_xticks(x, [str(lv) for lv in levels])
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel(label)
            if i == len(PAPER_METRICS) - 1:
                ax.set_xlabel(_label(f))
    return _finish(fig, out, "factors", f"{title}: mean and standard deviation per factor level")


def plot_interaction(df, a, b, out, title) -> list[Path]:
    plt = _setup()
    fig, axes = plt.subplots(1, len(PAPER_METRICS), figsize=(3.6 * len(PAPER_METRICS), 3.0))
    la, lb = _levels(df, a), _levels(df, b)
    x = np.arange(len(la))
    for ax, (m, label) in zip(axes, PAPER_METRICS.items()):
        vals = _values(df, m)
        for level in lb:
            sel = df[b] == level
            mean = [vals[sel & (df[a] == lv)].mean() for lv in la]
            std = [vals[sel & (df[a] == lv)].std() for lv in la]
            ax.errorbar(x, mean, yerr=std, fmt="o-", capsize=3, label=f"{b.split('.')[-1]} = {level}")
        ax.set_xticks(x, [str(v) for v in la])
        ax.set_xlabel(_label(a))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return _finish(fig, out, f"interaction_{a.split('.')[-1]}_x_{b.split('.')[-1]}",
                   f"{title}: interaction of {a} and {b} (mean, standard deviation)")


def plot_compare(df, factor, out, title) -> list[Path]:
    plt = _setup()
    metrics = {k: v for k, v in COMPARE.items() if k in df}
    cols = 4
    rows = int(np.ceil(len(metrics) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False)
    levels = _levels(df, factor)
    x = np.arange(len(levels))
    for ax, (m, label) in zip(axes.ravel(), metrics.items()):
        vals = df["success"].astype(float) if m == "success" else _values(df, m)
        mean = [vals[df[factor] == lv].mean() for lv in levels]
        std = [0.0 if m == "success" else vals[df[factor] == lv].std() for lv in levels]
        ax.bar(x, mean, yerr=np.nan_to_num(std), capsize=4, color="tab:blue", alpha=0.8)
        ax.set_xticks(x, [str(lv) for lv in levels], rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
        if m in ("solve_us.median", "tick_us.p99"):
            ax.set_yscale("log")
    for ax in axes.ravel()[len(metrics):]:
        ax.axis("off")
    return _finish(fig, out, f"compare_{factor.replace('.', '_')}",
                   f"{title}: comparison over {factor} (bars: mean, whiskers: standard deviation over runs)")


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
    fig, axes = plt.subplots(1, len(stages), figsize=(3.6 * len(stages), 3.2), sharey=False)
    centers = np.sqrt(edges[1:] * edges[:-1])
    for level in _levels(df, factor):
        if level not in hists:
            continue
        for ax, s in zip(axes, stages):
            c = hists[level][s]
            ax.step(centers, c / max(c.sum(), 1.0), where="mid", label=str(level))
    for ax, s in zip(axes, stages):
        ax.set_xscale("log")
        ax.set_xlabel(f"{s} time (us)")
        ax.set_ylabel("fraction of ticks")
        ax.axvline(1000.0, color="k", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    return _finish(fig, out, f"latency_{factor.replace('.', '_')}",
                   f"{title}: controller latency per tick over every run, by {factor} (dashed: the 1 ms period)")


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
