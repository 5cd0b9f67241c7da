"""Statistics of a campaign table (``waiter analyze DIR``), as in the paper's section V.C.

Per metric (R, T, S, slip, tick latency, solve latency) over the campaign's factors (the swept keys
with more than one level, and ``variant``):

- an ANOVA (statsmodels OLS, type-II sums of squares) with the main effects and every two-factor
  interaction (the paper's two-way ANOVA; with one factor it is one-way), alpha = 0.05;
- a one-sample Kolmogorov-Smirnov test of the standardised model residuals against N(0, 1);
- for each factor, Tukey-Kramer HSD pairwise comparisons of its levels on the ANOVA model's error
  term (family-wise error rate alpha = 0.05) with the estimated differences of means and their
  confidence intervals.

Runs whose metric is missing (a run that errored) are left out of that metric's model; failed
runs with metrics stay in (the paper's metrics are defined for a whole run). Outputs:
``DIR/analysis/analysis.md`` and one CSV per table.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd

ALPHA = 0.05
METRICS = {
    "R": "R (robustness, 1)",
    "T": "T (tracking error, m)",
    "S": "S (smoothness, 1)",
    "slip_max_m": "slip (m)",
    "tick_us.median": "tick latency median (us)",
    "solve_us.median": "solve latency median (us)",
}


def load_runs(directory: str | Path) -> tuple[pd.DataFrame, dict]:
    """The campaign table and its ``campaign.json`` (clear errors when either is missing)."""
    from robots.errors import WaiterError

    d = Path(directory)
    table, meta = d / "runs.csv", d / "campaign.json"
    if not table.is_file():
        raise WaiterError(f"{d}: no runs.csv (run `waiter campaign ... --out {d}` first)")
    try:
        df = pd.read_csv(table)
    except pd.errors.EmptyDataError:
        df = pd.DataFrame()
    if df.empty:
        raise WaiterError(f"{table} has no runs yet (the campaign was stopped before its first run finished): "
                          f"run `waiter campaign ... --out {d}` again to complete it")
    info = {"factors": [], "name": d.name}
    if meta.is_file():
        try:
            info = json.loads(meta.read_text())
        except ValueError:
            raise WaiterError(f"{meta} is damaged (not valid JSON): run `waiter campaign ... --out {d}` again to rewrite it") from None
    if "success" in df:
        df["success"] = df["success"].astype(str).str.lower().eq("true")
    return df, info


def active_factors(df: pd.DataFrame, info: dict) -> list[str]:
    """The campaign's factors that take more than one value in the table."""
    cands = [f for f in info.get("factors", []) if f in df]
    if "variant" in cands:  # a variant's settings are columns too; the label stands for them
        var_keys = {k for v in info.get("variants", []) for k in v if k != "label"}
        cands = [f for f in cands if f not in var_keys]
    return [f for f in cands if df[f].nunique(dropna=True) > 1]


def _model_data(df: pd.DataFrame, metric: str, factors: list[str]) -> pd.DataFrame:
    data = pd.DataFrame({"y": pd.to_numeric(df[metric], errors="coerce")})
    for i, f in enumerate(factors):
        data[f"f{i}"] = df[f].astype(str)
    return data.replace([np.inf, -np.inf], np.nan).dropna()


def anova_table(df: pd.DataFrame, metric: str, factors: list[str]):
    """(ANOVA table, fitted model) of ``metric`` on the factors and their pairwise interactions;
    ``(None, reason)`` when the data cannot support a model."""
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm

    data = _model_data(df, metric, factors)
    if len(data) < 3 or data["y"].std() == 0 or not factors:
        return None, f"{metric}: no variance or too few runs ({len(data)})"
    mains = [f"C(f{i})" for i in range(len(factors))]
    inter = [f"{a}:{b}" for j, a in enumerate(mains) for b in mains[j + 1 :]]
    for terms in (mains + inter, mains):
        model = smf.ols("y ~ " + " + ".join(terms), data=data).fit()
        if model.df_resid > 0:
            break
    else:
        return None, f"{metric}: no residual degrees of freedom (add repetitions)"
    table = anova_lm(model, typ=2)
    names = {f"C(f{i})": f for i, f in enumerate(factors)}
    table.index = [":".join(names.get(p, p) for p in str(ix).split(":")) for ix in table.index]
    table = table.rename(columns={"sum_sq": "sum_sq", "df": "df", "F": "F", "PR(>F)": "p"})
    table["mean_sq"] = table["sum_sq"] / table["df"]
    table["significant"] = (table["p"] < ALPHA).where(table["p"].notna())
    table.index.name = "source"
    return table[["df", "sum_sq", "mean_sq", "F", "p", "significant"]], model


def normality(model) -> dict:
    """One-sample Kolmogorov-Smirnov test of the standardised residuals against N(0, 1)."""
    from scipy import stats

    r = np.asarray(model.resid, float)
    z = (r - r.mean()) / r.std(ddof=1) if r.std(ddof=1) > 0 else r
    res = stats.kstest(z, "norm")
    return {"n": int(r.size), "ks_statistic": float(res.statistic), "p": float(res.pvalue), "normal_at_alpha": bool(res.pvalue >= ALPHA)}


def pairwise(model, factor_index: int, factor: str) -> pd.DataFrame | None:
    """Tukey-Kramer HSD of the fitted ANOVA ``model``'s response between the levels of one factor.

    The error term is the model's (residual mean square and degrees of freedom), not the pooled
    within-level variance of a one-way test: the other factors' effects then do not widen the
    intervals of this one (with a dominant factor, a one-way Tukey over a minor one has intervals as
    wide as the dominant effect). Level means are marginal means (exact for the balanced grids of
    the shipped campaigns); p-values and intervals come from the studentized range distribution.
    """
    from scipy.stats import studentized_range

    frame = model.model.data.frame
    groups = frame.groupby(f"f{factor_index}")["y"]
    means, counts = groups.mean(), groups.size()
    if len(means) < 2 or counts.min() < 2 or model.df_resid < 1:
        return None
    levels = sorted(means.index, key=_level_key)
    k, mse, dfe = len(levels), float(model.mse_resid), float(model.df_resid)
    q_crit = float(studentized_range.ppf(1.0 - ALPHA, k, dfe))
    rows = []
    for a, b in itertools.combinations(levels, 2):
        diff = float(means[b] - means[a])
        se = float(np.sqrt(mse / 2.0 * (1.0 / counts[a] + 1.0 / counts[b])))
        p = float(studentized_range.sf(abs(diff) / se, k, dfe)) if se > 0 else 0.0
        rows.append({"factor": factor, "group1": a, "group2": b, "mean_difference": diff, "p_adjusted": p,
                     "ci_lower": diff - q_crit * se, "ci_upper": diff + q_crit * se, "significant": p < ALPHA})
    return pd.DataFrame(rows)


def _level_key(level: str):
    try:
        return (0, float(level), "")
    except ValueError:
        return (1, 0.0, level)


def cell_summary(df: pd.DataFrame, factors: list[str]) -> pd.DataFrame:
    """Mean and standard deviation of every metric per cell, the success rate and the run count."""
    cols = [m for m in METRICS if m in df]
    g = df.groupby(factors, dropna=False) if factors else df.groupby(lambda _: "all")
    agg = g[cols].agg(["mean", "std"])
    agg.columns = [f"{a} {b}" for a, b in agg.columns]
    agg["success_rate"] = g["success"].mean()
    agg["runs"] = g.size()
    return agg.reset_index()


def markdown(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A GitHub Markdown table (no extra dependency)."""
    def fmt(v):
        if isinstance(v, (bool, np.bool_)):
            return "yes" if v else "no"
        if isinstance(v, (float, np.floating)):
            return "" if np.isnan(v) else format(v, floatfmt)
        return str(v)

    head = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def analyze(directory: str | Path) -> str:
    """Write the analysis of ``directory``'s campaign and return it as Markdown."""
    df, info = load_runs(directory)
    out = Path(directory) / "analysis"
    out.mkdir(exist_ok=True)
    factors = active_factors(df, info)
    md = [f"# Analysis of campaign `{info.get('name', '')}`", "",
          f"{len(df)} runs, {int(df['success'].sum()) if 'success' in df else 0} successful; factors: "
          + (", ".join(f"`{f}` ({df[f].nunique()} levels)" for f in factors) or "none"), ""]
    cells = cell_summary(df, factors)
    cells.to_csv(out / "cells.csv", index=False)
    md += ["## Cells (mean, standard deviation, success rate)", "", markdown(cells), ""]
    norm_rows, pair_tables = [], []
    for metric, label in METRICS.items():
        if metric not in df:
            continue
        md += [f"## {label}", ""]
        table, model = anova_table(df, metric, factors)
        if table is None:
            md += [f"No ANOVA: {model}.", ""]
            continue
        safe = metric.replace(".", "_")
        table.to_csv(out / f"anova_{safe}.csv")
        md += [f"ANOVA (type II, alpha = {ALPHA}):", "", markdown(table.reset_index()), ""]
        nrm = {"metric": metric, **normality(model)}
        norm_rows.append(nrm)
        md += [f"Kolmogorov-Smirnov on the standardised residuals: D = {nrm['ks_statistic']:.3f}, p = {nrm['p']:.3g}"
               f" ({'consistent with' if nrm['normal_at_alpha'] else 'not'} normal at alpha = {ALPHA}).", ""]
        for i, f in enumerate(factors):
            pw = pairwise(model, i, f)
            if pw is None:
                continue
            pw.insert(0, "metric", metric)
            pair_tables.append(pw)
            md += [f"Tukey HSD over `{f}`:", "", markdown(pw.drop(columns=["metric", "factor"])), ""]
    if norm_rows:
        pd.DataFrame(norm_rows).to_csv(out / "normality.csv", index=False)
    if pair_tables:
        pd.concat(pair_tables).to_csv(out / "pairwise.csv", index=False)
    text = "\n".join(md)
    (out / "analysis.md").write_text(text + "\n")
    return text
