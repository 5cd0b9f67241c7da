"""Statistics of a campaign table (``waiter analyze DIR``), as in the paper's section V.C.

Per metric (R, T, S, slip, tick latency, solve latency) over the campaign's factors (the swept keys
with more than one level, and ``variant``):

- an ANOVA (statsmodels OLS, type-II sums of squares) with the main effects and every two-factor
  interaction (the paper's two-way ANOVA; with one factor it is one-way), alpha = 0.05;
- normality of the model residuals: Lilliefors' test (Kolmogorov-Smirnov with the mean and spread
  estimated from the residuals, statsmodels; the verdict) and Shapiro-Wilk (a second opinion). A plain KS test of residuals
  standardised with their own mean and spread against N(0, 1) almost never rejects (its null
  distribution assumes known parameters), so it is not used;
- a rank-based check of each main effect that needs no normality: Kruskal-Wallis over the factor's
  levels (marginal over the other factors), reported beside the ANOVA's F test with whether the two
  agree at alpha;
- the direction of each main effect (the level means in the levels' order: increasing, decreasing
  or not monotone);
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
    _one_status_rule(df, d)
    if "success" in df:
        df["success"] = df["success"].astype(str).str.lower().eq("true")
    for col in numeric_columns(df):
        values = pd.to_numeric(df[col], errors="coerce")
        bad = df[col].notna() & values.isna()
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise WaiterError(f"{table}: column {col!r}, row {i + 1} (line {i + 2}) holds {df[col].iloc[i]!r}, not a number "
                              "(the file was edited or damaged; `waiter campaign ... --out DIR` rebuilds it from runs/)")
        df[col] = values
    return df, info


def status_rules(df: pd.DataFrame) -> set[str]:
    """The status rules of a table's rows (rows without the column: ``first_event``)."""
    if "status_rule" not in df:
        return {"first_event"}
    return {"first_event" if pd.isna(v) or v == "" else str(v) for v in df["status_rule"]}


def _one_status_rule(df: pd.DataFrame, d: Path) -> None:
    """Refuse a table whose rows' statuses mean different things (:data:`~benchmarks.episode.stop.STATUS_RULE`)."""
    from robots.errors import WaiterError

    from ..episode.stop import STATUS_RULE

    rules = status_rules(df)
    old = int((df["status"] == "qp_failure").sum()) if "status" in df else 0
    if len(rules) > 1 or old:
        why = (f"its rows' statuses follow different rules ({', '.join(sorted(rules))})" if len(rules) > 1 else
               f"{old} of its rows have the status qp_failure of the earlier rule (first_event), which did not say what "
               "happened to the object")
        raise WaiterError(f"{d / 'runs.csv'}: {why}; a status is now the run's physical outcome ({STATUS_RULE!r}): "
                          f"bring the table to it with `waiter relabel {d}`")


def numeric_columns(df: pd.DataFrame) -> list[str]:
    """The metric columns of a campaign table that hold numbers (every metric but status and error)."""
    from .store import METRIC_COLUMNS

    names = [c for c in METRIC_COLUMNS if c not in ("status", "success", "error", "status_rule")] + list(METRICS)
    return [c for c in dict.fromkeys(names) if c in df]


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


def normality(residuals) -> dict:
    """Lilliefors' test (the normal's mean and variance estimated from the sample) and Shapiro-Wilk
    of a model's residuals; ``normal_at_alpha``: Lilliefors does not reject at ``ALPHA`` (Shapiro-Wilk
    is the second opinion; with both as a joint verdict the false rejection rate would be ~2 alpha)."""
    from scipy import stats
    from statsmodels.stats.diagnostic import lilliefors

    r = np.asarray(residuals, float)
    if r.size < 4 or not r.std() > 0:
        return {"n": int(r.size), "lilliefors_statistic": np.nan, "lilliefors_p": np.nan, "shapiro_w": np.nan,
                "shapiro_p": np.nan, "normal_at_alpha": False}
    d, p_l = lilliefors(r, dist="norm", pvalmethod="table")
    w, p_s = stats.shapiro(r)
    return {"n": int(r.size), "lilliefors_statistic": float(d), "lilliefors_p": float(p_l), "shapiro_w": float(w),
            "shapiro_p": float(p_s), "normal_at_alpha": bool(p_l >= ALPHA)}


def main_effects(df: pd.DataFrame, metric: str, factors: list[str], anova: pd.DataFrame) -> pd.DataFrame:
    """Per factor: the ANOVA's F and p, Kruskal-Wallis' H and p over the factor's levels, whether the
    two agree at ``ALPHA``, and the direction of the effect from the level means."""
    from scipy import stats

    data = _model_data(df, metric, factors)
    rows = []
    for i, f in enumerate(factors):
        groups = data.groupby(f"f{i}")["y"]
        levels = sorted(groups.groups, key=_level_key)
        samples = [groups.get_group(lv).to_numpy() for lv in levels]
        try:
            h, p_kw = stats.kruskal(*samples)
        except ValueError:  # every value identical
            h, p_kw = np.nan, np.nan
        means = np.array([x.mean() for x in samples])
        steps = np.diff(means)
        direction = "increasing" if (steps > 0).all() else "decreasing" if (steps < 0).all() else "not monotone"
        F, p = (float(anova.loc[f, "F"]), float(anova.loc[f, "p"])) if f in anova.index else (np.nan, np.nan)
        agree = (p < ALPHA) == (p_kw < ALPHA) if np.isfinite(p) and np.isfinite(p_kw) else np.nan
        rows.append({"metric": metric, "factor": f, "F": F, "p": p, "anova_significant": p < ALPHA,
                     "kruskal_H": float(h), "kruskal_p": float(p_kw), "kruskal_significant": p_kw < ALPHA,
                     "agree": agree, "direction": direction,
                     "level_means": " / ".join(f"{lv}: {m:.4g}" for lv, m in zip(levels, means))})
    return pd.DataFrame(rows)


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
    norm_rows, pair_tables, effect_tables = [], [], []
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
        nrm = {"metric": metric, **normality(model.resid)}
        norm_rows.append(nrm)
        md += [f"Normality of the residuals: Lilliefors D = {nrm['lilliefors_statistic']:.3f}, p = {nrm['lilliefors_p']:.3g};"
               f" Shapiro-Wilk W = {nrm['shapiro_w']:.3f}, p = {nrm['shapiro_p']:.3g}"
               f" (Lilliefors: {'consistent with' if nrm['normal_at_alpha'] else 'not'} normal at alpha = {ALPHA}).", ""]
        eff = main_effects(df, metric, factors, table)
        effect_tables.append(eff)
        md += ["Main effects, ANOVA beside Kruskal-Wallis (rank-based, no normality assumed):", "",
               markdown(eff.drop(columns=["metric"])), ""]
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
    if effect_tables:
        pd.concat(effect_tables).to_csv(out / "effects.csv", index=False)
    text = "\n".join(md)
    (out / "analysis.md").write_text(text + "\n")
    return text


def one_variant(df: pd.DataFrame, variant: str, directory: str | Path) -> pd.DataFrame:
    """The rows of one variant of a campaign table (a clear error naming the variants it has)."""
    from robots.errors import WaiterError

    present = sorted(df["variant"].dropna().astype(str).unique()) if "variant" in df else []
    if variant not in present:
        raise WaiterError(f"{directory}: no variant {variant!r} in its runs.csv "
                          f"({'its variants: ' + ', '.join(present) if present else 'it has no variants'})")
    return df[df["variant"].astype(str) == variant].reset_index(drop=True)


def compare(campaigns: dict[str, str | Path | tuple[str | Path, str | None]]) -> tuple[pd.DataFrame, str]:
    """Side by side, the ANOVAs of campaigns over the same factors (e.g. the paper's grid under two
    object-task formulations): one row per metric and source (main effects and two-factor
    interactions), per campaign F, p, significant and, for main effects, the direction and
    Kruskal-Wallis' verdict; plus each campaign's outcome counts. A campaign is a directory, or a
    (directory, variant) pair for the runs of one of its variants (e.g. one solver of a campaign
    that sweeps several). Returns (table, Markdown)."""
    from robots.errors import WaiterError

    if len(campaigns) < 2:
        raise WaiterError("compare needs at least two campaigns (LABEL=DIR each)")
    wide, outcomes = None, []
    for label, source in campaigns.items():
        directory, variant = source if isinstance(source, tuple) else (source, None)
        df, info = load_runs(directory)
        if variant is not None:
            df = one_variant(df, variant, directory)
        factors = active_factors(df, info)
        counts = df["status"].value_counts().to_dict() if "status" in df else {}
        where = f"{directory}:{variant}" if variant is not None else directory
        outcomes.append(f"- **{label}** (`{where}`): {len(df)} runs, "
                        + ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1])))
        rows = []
        for metric in METRICS:
            if metric not in df:
                continue
            table, _ = anova_table(df, metric, factors)
            if table is None:
                continue
            eff = main_effects(df, metric, factors, table).set_index("factor")
            for source, r in table.drop(index="Residual", errors="ignore").iterrows():
                e = eff.loc[source] if source in eff.index else None
                rows.append({"metric": metric, "source": source, f"{label} F": r["F"], f"{label} p": r["p"],
                             f"{label} significant": bool(r["p"] < ALPHA),
                             f"{label} direction": e["direction"] if e is not None else "",
                             f"{label} Kruskal-Wallis p": e["kruskal_p"] if e is not None else np.nan})
        part = pd.DataFrame(rows)
        wide = part if wide is None else wide.merge(part, on=["metric", "source"], how="outer")
    wide["metric"] = pd.Categorical(wide["metric"], list(METRICS))
    wide = wide.sort_values(["metric", "source"], key=lambda c: c.map(lambda x: (x.count(":"), x)) if c.name == "source" else c)
    md = ["# Campaigns compared", "", *outcomes, "",
          f"Type-II ANOVA per campaign (alpha = {ALPHA}); direction of the level means for main effects; "
          "Kruskal-Wallis p for main effects (rank-based).", "", markdown(wide.astype({"metric": str}), ".3g")]
    return wide, "\n".join(md)
