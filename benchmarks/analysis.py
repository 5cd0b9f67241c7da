"""Statistics of a campaign table (``waiter analyze DIR``), as in the paper's section V.C.

Per metric (R, T, S, slip, tick latency, solve latency) over the campaign's factors (the swept keys
with more than one level, and ``variant``):

- an ANOVA (statsmodels OLS, type-II sums of squares) with the main effects and every two-factor
  interaction (the paper's two-way ANOVA; with one factor it is one-way), alpha = 0.05;
- a one-sample Kolmogorov-Smirnov test of the standardised model residuals against N(0, 1);
- for each factor, Tukey's HSD pairwise comparisons of its levels (family-wise error rate
  alpha = 0.05) with the estimated differences of means and their confidence intervals.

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
    df = pd.read_csv(table)
    info = json.loads(meta.read_text()) if meta.is_file() else {"factors": [], "name": d.name}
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


def pairwise(df: pd.DataFrame, metric: str, factor: str) -> pd.DataFrame | None:
    """Tukey HSD of ``metric`` between the levels of ``factor`` (differences of means, CIs)."""
    from statsmodels.stats.multicomp import pairwise_tukeyhsd

    data = _model_data(df, metric, [factor])
    if data["f0"].nunique() < 2 or data["y"].std() == 0 or data.groupby("f0").size().min() < 2:
        return None
    res = pairwise_tukeyhsd(data["y"].to_numpy(), data["f0"].to_numpy(), alpha=ALPHA)
    pairs = list(itertools.combinations(res.groupsunique, 2))  # the order of statsmodels' results
    return pd.DataFrame({
        "factor": factor,
        "group1": [a for a, _ in pairs],
        "group2": [b for _, b in pairs],
        "mean_difference": res.meandiffs,
        "p_adjusted": res.pvalues,
        "ci_lower": res.confint[:, 0],
        "ci_upper": res.confint[:, 1],
        "significant": res.reject,
    })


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
        for f in factors:
            pw = pairwise(df, metric, f)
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
