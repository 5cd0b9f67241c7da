"""The campaign statistics reproduce a hand-computed two-way ANOVA on a synthetic table."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from benchmarks.campaign.analysis import analyze


def _synthetic(tmp_path, reps=4, seed=1):
    rng = np.random.default_rng(seed)
    rows = []
    effect = {0.4: -0.1, 0.7: 0.0, 1.0: 0.1}  # friction matters, side does not
    for mu, e in effect.items():
        for d in (0.06, 0.1):
            for r in range(reps):
                rows.append({"run_index": len(rows), "run_id": f"r{len(rows)}", "object.friction": mu, "object.side": d,
                             "scenario.seed": r, "R": 0.3 + e + rng.normal(0, 0.02), "success": True, "status": "success"})
    df = pd.DataFrame(rows)
    df.to_csv(tmp_path / "runs.csv", index=False)
    (tmp_path / "campaign.json").write_text(json.dumps({"name": "synthetic", "factors": ["object.friction", "object.side"]}))
    return df


def _hand_anova(df):
    """Classical balanced two-way ANOVA with interaction."""
    y, a, b = df["R"].to_numpy(), df["object.friction"].to_numpy(), df["object.side"].to_numpy()
    la, lb = np.unique(a), np.unique(b)
    r = len(y) // (la.size * lb.size)
    g = y.mean()
    ma = {x: y[a == x].mean() for x in la}
    mb = {x: y[b == x].mean() for x in lb}
    mab = {(i, j): y[(a == i) & (b == j)].mean() for i in la for j in lb}
    ss_a = lb.size * r * sum((ma[i] - g) ** 2 for i in la)
    ss_b = la.size * r * sum((mb[j] - g) ** 2 for j in lb)
    ss_ab = r * sum((mab[i, j] - ma[i] - mb[j] + g) ** 2 for i in la for j in lb)
    ss_e = sum(((y[(a == i) & (b == j)] - mab[i, j]) ** 2).sum() for i in la for j in lb)
    df_e = len(y) - la.size * lb.size
    out = {}
    for name, ss, dof in (("object.friction", ss_a, la.size - 1), ("object.side", ss_b, lb.size - 1),
                          ("object.friction:object.side", ss_ab, (la.size - 1) * (lb.size - 1))):
        F = (ss / dof) / (ss_e / df_e)
        out[name] = (ss, F, stats.f.sf(F, dof, df_e))
    return out


def test_anova_matches_the_hand_computation(tmp_path):
    df = _synthetic(tmp_path)
    text = analyze(tmp_path)
    table = pd.read_csv(tmp_path / "analysis" / "anova_R.csv", index_col=0)
    for source, (ss, F, p) in _hand_anova(df).items():
        assert table.loc[source, "sum_sq"] == pytest.approx(ss, rel=1e-9)
        assert table.loc[source, "F"] == pytest.approx(F, rel=1e-9)
        assert table.loc[source, "p"] == pytest.approx(p, rel=1e-6)
    assert bool(table.loc["object.friction", "significant"]) and not bool(table.loc["object.side", "significant"])
    assert "## R (robustness, 1)" in text and "Tukey HSD over `object.friction`" in text


def test_pairwise_differences_and_normality(tmp_path):
    df = _synthetic(tmp_path, reps=6, seed=3)
    analyze(tmp_path)
    pw = pd.read_csv(tmp_path / "analysis" / "pairwise.csv")
    row = pw[(pw["factor"] == "object.friction") & (pw["group1"] == 0.4) & (pw["group2"] == 1.0)].iloc[0]
    means = df.groupby("object.friction")["R"].mean()
    assert row["mean_difference"] == pytest.approx(means[1.0] - means[0.4], rel=1e-9)
    assert row["significant"] and row["ci_lower"] < row["mean_difference"] < row["ci_upper"]
    side = pw[pw["factor"] == "object.side"].iloc[0]
    assert not side["significant"]
    nrm = pd.read_csv(tmp_path / "analysis" / "normality.csv").set_index("metric")
    assert nrm.loc["R", "normal_at_alpha"]  # Gaussian noise by construction
    assert 0.0 <= nrm.loc["R", "lilliefors_statistic"] <= 1.0 and 0.0 < nrm.loc["R", "shapiro_w"] <= 1.0
    eff = pd.read_csv(tmp_path / "analysis" / "effects.csv").set_index("factor")
    assert eff.loc["object.friction", "kruskal_significant"] and eff.loc["object.friction", "direction"] == "increasing"
    assert eff.loc["object.friction", "agree"]


def test_normality_tests_hold_their_level_and_reject_heavy_tails():
    """On normal samples of a campaign's size (n = 135) Lilliefors rejects at about alpha (a plain
    KS test with estimated parameters would almost never reject), and a Student-t(2) sample is
    rejected most of the time."""
    from benchmarks.campaign.analysis import ALPHA, normality
    from statsmodels.stats.diagnostic import lilliefors

    rng = np.random.default_rng(0)
    trials = 400
    normal = [lilliefors(rng.normal(3.0, 2.0, 135), pvalmethod="table")[1] < ALPHA for _ in range(trials)]
    rate = np.mean(normal)
    assert abs(rate - ALPHA) < 3 * np.sqrt(ALPHA * (1 - ALPHA) / trials), rate  # within 3 standard errors
    heavy = [not normality(rng.standard_t(2, 135))["normal_at_alpha"] for _ in range(100)]
    assert np.mean(heavy) > 0.8


def test_kruskal_wallis_flags_an_effect_the_anova_misses_on_outliers(tmp_path):
    """A shift of the median with a few huge outliers: the rank test sees the effect, the F test's
    error term is inflated by the outliers; the table reports the disagreement."""
    rng = np.random.default_rng(5)
    rows = []
    for mu, shift in ((0.4, 0.0), (0.7, 0.5), (1.0, 1.0)):
        for d in (0.06, 0.1):
            for r in range(10):
                y = shift + rng.normal(0, 0.2)
                rows.append({"run_index": len(rows), "object.friction": mu, "object.side": d, "R": y, "success": True})
    df = pd.DataFrame(rows)
    df.loc[[0, 25, 47], "R"] += [200.0, -150.0, 180.0]
    df.to_csv(tmp_path / "runs.csv", index=False)
    (tmp_path / "campaign.json").write_text(json.dumps({"name": "outliers", "factors": ["object.friction", "object.side"]}))
    analyze(tmp_path)
    eff = pd.read_csv(tmp_path / "analysis" / "effects.csv").set_index("factor")
    row = eff.loc["object.friction"]
    assert row["kruskal_significant"] and not row["anova_significant"] and not row["agree"]
    nrm = pd.read_csv(tmp_path / "analysis" / "normality.csv").set_index("metric")
    assert not nrm.loc["R", "normal_at_alpha"]


def test_compare_puts_two_campaigns_side_by_side(tmp_path):
    from benchmarks.campaign.analysis import compare

    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    _synthetic(a, reps=5, seed=6)
    df = _synthetic(b, reps=5, seed=7)
    df["R"] = 0.3 + np.random.default_rng(8).normal(0, 0.02, len(df)) + np.where(df["object.side"] > 0.08, 0.1, 0.0)
    df.to_csv(b / "runs.csv", index=False)
    table, text = compare({"A": a, "B": b})
    r = table[(table["metric"] == "R")].set_index("source")
    assert r.loc["object.friction", "A significant"] and not r.loc["object.friction", "B significant"]
    assert r.loc["object.side", "B significant"] and r.loc["object.side", "B direction"] == "increasing"
    assert "object.friction:object.side" in r.index and "| R | object.friction |" in text


def test_compare_takes_the_variants_of_one_campaign_apart(tmp_path):
    """``DIR:VARIANT`` compares the variants of one table as separate campaigns: each variant's ANOVA
    is its own runs' (friction matters in one, side in the other; the first the same table as its
    runs stored alone give), and an unknown variant is an error
    naming the variants there are."""
    from benchmarks.campaign.analysis import compare
    from robots.errors import WaiterError

    one, two = _synthetic(tmp_path, reps=5, seed=6), _synthetic(tmp_path, reps=5, seed=7)
    two["R"] = 0.3 + np.random.default_rng(8).normal(0, 0.02, len(two)) + np.where(two["object.side"] > 0.08, 0.1, 0.0)
    both = pd.concat([one.assign(variant="a"), two.assign(variant="b")], ignore_index=True)
    both.to_csv(tmp_path / "runs.csv", index=False)
    (tmp_path / "campaign.json").write_text(json.dumps({"name": "two", "factors": ["object.friction", "object.side", "variant"],
                                                        "variants": [{"label": "a"}, {"label": "b"}]}))
    table, text = compare({"A": (tmp_path, "a"), "B": (tmp_path, "b")})
    r = table[(table["metric"] == "R")].set_index("source")
    assert "variant" not in r.index
    assert r.loc["object.friction", "A significant"] and not r.loc["object.friction", "B significant"]
    assert r.loc["object.side", "B significant"]
    assert f"`{tmp_path}:a`): 30 runs" in text
    alone = tmp_path / "alone"
    alone.mkdir()
    _synthetic(alone, reps=5, seed=6)
    apart, _ = compare({"A": alone, "B": (tmp_path, "b")})
    pd.testing.assert_frame_equal(apart, table)
    with pytest.raises(WaiterError, match="no variant 'c'.*its variants: a, b"):
        compare({"A": (tmp_path, "a"), "C": (tmp_path, "c")})


def test_analysis_of_a_missing_directory_is_a_clear_error(tmp_path):
    from robots.errors import WaiterError

    with pytest.raises(WaiterError, match="no runs.csv"):
        analyze(tmp_path / "nothing")


def test_tukey_on_the_model_error_equals_statsmodels_in_a_one_way_design(tmp_path):
    """With one factor the model's error term is the pooled within-level variance, so the
    Tukey-Kramer table must equal statsmodels' pairwise_tukeyhsd; with a dominant second factor
    the model's intervals for the minor factor are narrower than a one-way test's."""
    from statsmodels.stats.multicomp import pairwise_tukeyhsd

    df = _synthetic(tmp_path, reps=5, seed=4)
    one = df[df["object.side"] == 0.06].drop(columns=["object.side"])
    d1 = tmp_path / "one"
    d1.mkdir()
    one.to_csv(d1 / "runs.csv", index=False)
    (d1 / "campaign.json").write_text(json.dumps({"name": "one", "factors": ["object.friction"]}))
    analyze(d1)
    pw = pd.read_csv(d1 / "analysis" / "pairwise.csv")
    ref = pairwise_tukeyhsd(one["R"].to_numpy(), one["object.friction"].astype(str).to_numpy(), alpha=0.05)
    assert np.allclose(pw["mean_difference"], ref.meandiffs, rtol=1e-9)
    assert np.allclose(pw["p_adjusted"], ref.pvalues, atol=1e-3)
    assert np.allclose(pw[["ci_lower", "ci_upper"]].to_numpy(), ref.confint, rtol=1e-6)
    analyze(tmp_path)
    two = pd.read_csv(tmp_path / "analysis" / "pairwise.csv")
    side = two[two["factor"] == "object.side"].iloc[0]
    oneway = pairwise_tukeyhsd(df["R"].to_numpy(), df["object.side"].astype(str).to_numpy(), alpha=0.05)
    assert side["ci_upper"] - side["ci_lower"] < 0.5 * float(np.diff(oneway.confint[0])[0])
