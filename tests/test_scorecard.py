"""The scorecard: normalised scores against closed-form cases, the bootstrap against scipy's
and against its nominal coverage, and the metadata of a result."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from agents.scorecard import (
    iqm,
    regime_label,
    run_metadata,
    scorecard,
    stratified_bootstrap_indices,
)


def test_regime_labels_are_the_six_strata():
    assert regime_label(None) == "calm"
    assert regime_label({"storm": False, "eddy": "none"}) == "calm"
    assert regime_label({"storm": True, "eddy": "none"}) == "storm"
    assert regime_label({"storm": False, "eddy": "inside"}) == "eddy inside"
    assert regime_label({"storm": False, "eddy": "onset"}) == "eddy onset"
    assert regime_label({"storm": False, "eddy": "decay"}) == "eddy decay"
    assert regime_label({"storm": True, "eddy": "decay"}) == "storm + strong current"


def test_bootstrap_resamples_within_each_stratum():
    strata = ["a"] * 5 + ["b"] * 3 + ["a"] * 2 + ["c"]
    idx = stratified_bootstrap_indices(strata, 400, seed=1)
    labels = np.asarray(strata)
    assert idx.shape == (400, len(strata))
    for row in idx:  # every replicate keeps each stratum's size, drawing only its members
        assert sorted(labels[row].tolist()) == sorted(strata)
    # with replacement: some replicate repeats an episode of stratum "a" (7 members)
    assert any(len(set(row[:7])) < 7 for row in idx)
    assert np.array_equal(idx, stratified_bootstrap_indices(strata, 400, seed=1))


def test_iqm_is_the_middle_half_mean():
    assert iqm([0, 1, 2, 3, 4, 5, 6, 100]) == pytest.approx(np.mean([2, 3, 4, 5]))


def test_normalised_score_is_the_ratio_of_mean_gains_per_regime():
    # storm: passive 0, top 10 and 30 (mean gain 20); the agent gains 5 and 25 (mean 15):
    # 0.75. calm: passive 1, top 2 and 4 (gain 2), the agent 2 and 2 (gain 1): 0.5.
    regimes = ["storm", "storm", "calm", "calm"]
    returns = {"passive": [0, 0, 1, 1], "top": [10, 30, 2, 4], "agent": [5, 25, 2, 2]}
    card = scorecard(returns, regimes=regimes, top="top", static="agent", baseline="passive",
                     n_bootstrap=200)
    agent = card["policies"]["agent"]
    assert agent["storm"]["mean"] == pytest.approx(0.75, rel=1e-12)
    assert agent["calm"]["mean"] == pytest.approx(0.5, rel=1e-12)
    # pooled: gains 5+25+1+1 = 32 of 10+30+1+3 = 44
    assert agent["all"]["mean"] == pytest.approx(32 / 44, rel=1e-12)
    assert card["policies"]["top"]["all"]["mean"] == pytest.approx(1.0, rel=1e-12)
    assert card["policies"]["passive"]["all"]["mean"] == 0.0
    # headroom (top - static) / (top - passive) = (44 - 32) / 44
    assert card["headroom"]["mean"] == pytest.approx(12 / 44, rel=1e-12)
    assert agent["difference"]["mean"] == pytest.approx(np.mean([5, 25, 1, 1]), rel=1e-12)
    assert card["regimes"] == {"calm": 2, "storm": 2}


def test_default_top_is_the_per_episode_best_of_all():
    returns = {"passive": [0.0, 0.0], "a": [4.0, 1.0], "b": [2.0, 3.0]}
    card = scorecard(returns, regimes=["storm", "storm"], n_bootstrap=100)
    # top = (4, 3), gain 7; a gains 5, b gains 5
    assert card["policies"]["a"]["all"]["mean"] == pytest.approx(5 / 7, rel=1e-12)
    assert card["top"].startswith("best known")


def test_site_weighted_score_is_the_weighted_gain_over_the_weighted_top_gain():
    regimes = ["calm", "storm", "storm"]
    returns = {"passive": [0.0, 0.0, 0.0], "top": [1.0, 2.0, 4.0], "x": [1.0, 0.0, 2.0]}
    w = [3.0, 0.5, 0.5]
    card = scorecard(returns, regimes=regimes, top="top", weights=w, n_bootstrap=100)
    # (3 x 1 + 0.5 x 0 + 0.5 x 2) / (3 x 1 + 0.5 x 2 + 0.5 x 4) = 4 / 6
    assert card["policies"]["x"]["site"]["mean"] == pytest.approx(4.0 / 6.0, rel=1e-12)
    assert card["policies"]["top"]["site"]["mean"] == pytest.approx(1.0, rel=1e-12)


def test_paired_interval_matches_scipy_bootstrap_in_one_stratum():
    """One stratum: our percentile interval of the mean paired difference and scipy's
    (``method="percentile"``) estimate the same quantiles; with 4000 replicates each the
    bounds' Monte Carlo error is ~2 % of the width, so they must agree within 10 %."""
    rng = np.random.default_rng(7)
    base = rng.normal(-1000.0, 300.0, 60)  # a sea-state spread common to both policies
    agent = base + rng.normal(2.0, 4.0, 60)
    card = scorecard({"passive": base - 50.0, "lqg": base, "agent": agent},
                     regimes=["storm"] * 60, baseline="lqg", n_bootstrap=4000, seed=3)
    ours = card["policies"]["agent"]["difference"]["ci"]
    ref = stats.bootstrap((agent - base,), np.mean, n_resamples=4000, method="percentile",
                          confidence_level=0.95, random_state=11).confidence_interval
    width = ref.high - ref.low
    assert abs(ours[0] - ref.low) < 0.1 * width and abs(ours[1] - ref.high) < 0.1 * width


@pytest.mark.slow
def test_stratified_interval_covers_the_true_mean_at_its_level():
    """Coverage of the paired difference's 95 % interval over 300 synthetic evaluations of
    three strata (sizes 30, 20, 10, different means and spreads; stratified resampling of a
    stratified design). Measured: 92.7 % (mean width 1.57); percentile intervals of small
    strata undercover slightly (ignoring the strata: 95.0 %, width 1.82, the spread between
    strata counted although the design fixes their sizes). The binomial standard error of
    300 trials is 1.5 %: [0.90, 0.985] fails for an interval that does not resample (width
    0) or resamples the wrong thing, not for the bootstrap's own small bias."""
    rng = np.random.default_rng(0)
    sizes, means, sds = (30, 20, 10), (1.0, 3.0, -2.0), (2.0, 5.0, 1.0)
    true = sum(n * m for n, m in zip(sizes, means, strict=True)) / sum(sizes)
    regimes = [g for g, n in zip(("a", "b", "c"), sizes, strict=True) for _ in range(n)]
    hits = 0
    for trial in range(300):
        d = np.concatenate([rng.normal(m, s, n) for n, m, s in zip(sizes, means, sds, strict=True)])
        card = scorecard({"passive": np.zeros(60), "x": d}, regimes=regimes,
                         top="x", baseline="passive", n_bootstrap=500, seed=trial)
        lo, hi = card["policies"]["x"]["difference"]["ci"]
        hits += lo <= true <= hi
    assert 0.90 <= hits / 300 <= 0.985, hits


def test_cost_against_its_limit():
    card = scorecard({"passive": [0.0, 0.0, 0.0], "x": [1.0, 2.0, 3.0]},
                     regimes=["calm"] * 3, costs={"x": [0.0, 40.0, 10.0]}, cost_limit=36.0,
                     n_bootstrap=100)
    cost = card["policies"]["x"]["cost"]
    assert cost["mean"] == pytest.approx(50.0 / 3, rel=1e-12)
    assert cost["limit"] == 36.0 and cost["episodes_over_limit"] == 1


def test_inputs_are_checked():
    with pytest.raises(ValueError, match="one return per episode"):
        scorecard({"passive": [0.0, 1.0], "x": [1.0]}, regimes=["calm", "calm"])
    with pytest.raises(ValueError, match="passive reference"):
        scorecard({"x": [1.0]}, regimes=["calm"])


def test_metadata_names_the_code_the_versions_and_the_episodes():
    meta = run_metadata(env_id="tlp_env/StationKeeping-v2", env_kwargs={"control_dt": 1.0},
                        seeds=range(3))
    assert meta["commit"] and meta["env_id"] == "tlp_env/StationKeeping-v2"
    assert meta["seeds"] == [0, 1, 2] and meta["env_kwargs"] == {"control_dt": 1.0}
    assert {"numpy", "scipy", "numba"} <= set(meta["versions"])
