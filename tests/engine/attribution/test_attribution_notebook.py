"""The attribution as a notebook uses it (issue 14): the README's example end to end, and shap's
plots showing the app's visit-weighted numbers when asked to."""

from __future__ import annotations

import numpy as np
import pytest

from engine.attribution import attribute_reward


def test_weighted_explanation_repeats_rows_so_shap_means_match_the_summary(
    torch_reward, background, explained
) -> None:
    shap = pytest.importorskip("shap")
    rows, weights = explained
    states = np.arange(len(rows), dtype=np.int64) + 40
    attribution = attribute_reward(torch_reward, background, rows, weights, row_states=states)

    plain = attribution.to_shap_explanation()
    assert plain.values.shape == (len(rows), 5)
    assert list(plain.instance_names) == [f"s{s}" for s in states]
    weighted = attribution.to_shap_explanation(weighted=True)
    assert weighted.values.shape == (int(weights.sum()), 5)
    # What shap.plots.bar draws is Explanation.abs.mean(0): now the app's mean |phi|.
    bar = weighted.abs.mean(0).values
    np.testing.assert_allclose(bar, [s.mean_abs for s in attribution.summary], rtol=1e-12)
    unweighted_bar = plain.abs.mean(0).values
    assert not np.allclose(unweighted_bar, bar)  # why the option exists

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shap.plots.bar(weighted, show=False)
    shap.plots.beeswarm(weighted, show=False)
    plt.close("all")


def test_weighted_needs_whole_visit_counts(torch_reward, background, explained) -> None:
    pytest.importorskip("shap")
    rows, weights = explained
    attribution = attribute_reward(torch_reward, background, rows, weights + 0.5)
    with pytest.raises(ValueError, match="whole numbers"):
        attribution.to_shap_explanation(weighted=True)


def test_the_readme_attribution_example_runs() -> None:
    """The README's "Attribution in a notebook" example, line for line."""
    pytest.importorskip("shap")
    from engine import (
        TabularModel,
        WorldConfig,
        attribute_reward,
        feature_matrix,
        learn_reward,
        simulate_demonstrations,
        visited_states,
    )

    cfg = WorldConfig(slip=0.1)
    demos = simulate_demonstrations(cfg, "naive", n=15, seed=0)
    learned = learn_reward(cfg, demos, seed=0)
    model = TabularModel.from_config(cfg)
    features = feature_matrix(model)  # (S - 1, 5): every non-absorbing state
    state_ids, counts = visited_states(demos, model.state_index)
    attribution = attribute_reward(
        learned.reward_function, features, features[state_ids], counts, row_states=state_ids
    )
    for item in attribution.summary:
        assert item.effect in ("rises", "falls", "negligible")
    explanation = attribution.to_shap_explanation(weighted=True)  # shap's plots, app's numbers
    np.testing.assert_allclose(
        explanation.abs.mean(0).values, [s.mean_abs for s in attribution.summary], rtol=1e-12
    )
    assert len(explanation.values) == counts.sum()
