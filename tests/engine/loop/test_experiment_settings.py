"""`ExperimentSettings` validates itself (issue 15), and `parallel` runs any job it is given.

The CLI used to repeat every range check; now the settings raise `SettingError` (a
ValueError) naming the bad field, and the CLI says the same problem with its flag.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from engine.errors import SettingError
from engine.loop.experiment import ExperimentSettings
from engine.loop.parallel import run_in_processes


@pytest.mark.parametrize(
    ("changes", "field", "problem"),
    [
        ({"slips": ()}, "slips", "needs at least one slip level"),
        ({"slips": (0.0, 1.5)}, "slips", "must be between 0 and 1"),
        ({"slips": (float("nan"),)}, "slips", "must be between 0 and 1"),
        ({"seeds": ()}, "seeds", "needs at least one seed"),
        ({"seeds": (-1, 1)}, "seeds", "must be whole numbers 0 or more"),
        ({"rounds": -1}, "rounds", "must be 0 or more, got -1"),
        ({"rounds": 1.5}, "rounds", "must be a whole number"),
        ({"episodes": 0}, "episodes", "must be 1 or more"),
        ({"episodes": 10**7}, "episodes", "must be 1000000 or fewer"),
        ({"workers": 0}, "workers", "must be 1 or more"),
        ({"initial_demonstrations": 0}, "initial_demonstrations", "must be 1 or more"),
        ({"corrective_demonstrations": 0}, "corrective_demonstrations", "must be 1 or more"),
        ({"sampled_demonstrations": -1}, "sampled_demonstrations", "must be 0 or more"),
        ({"condition": "loud"}, "condition", "must be one of 'explained', 'shap-only'"),
        ({"explainer": "bard"}, "explainer", "must be one of 'offline', 'gemini'"),
        ({"learner": "robot"}, "learner", "must be one of 'people', 'paper'"),
        ({"sampling": "newest"}, "sampling", "must be one of 'uniform', 'recency'"),
        ({"failure_weight": -1.0}, "failure_weight", "must be a number from 0 to 1000"),
        ({"recency_weight": 1e9}, "recency_weight", "must be a number from 0 to 1000"),
    ],
)
def test_a_bad_setting_is_a_value_error_naming_its_field(
    changes: dict[str, Any], field: str, problem: str
) -> None:
    with pytest.raises(SettingError) as info:
        ExperimentSettings(**changes)
    assert isinstance(info.value, ValueError)
    assert info.value.field == field
    assert problem in info.value.problem
    assert str(info.value).startswith(f"{field} {problem}")


def test_the_defaults_and_the_edges_are_accepted() -> None:
    ExperimentSettings()
    ExperimentSettings(slips=(0.0, 1.0), rounds=0, episodes=1, workers=1, sampled_demonstrations=0)


def _square(
    number: int,
    *,
    progress: Callable[[Any], None],
    should_stop: Callable[[], bool] | None,
) -> int:
    """A job: reports its number twice (once kept, once dropped by the filter), squares it."""
    progress(number)
    progress(-number)
    assert should_stop is not None and not should_stop()
    return number * number


def _positive(event: int) -> bool:
    """The filter: only positive events reach the parent."""
    return event > 0


def test_parallel_runs_the_job_it_is_given_in_order() -> None:
    events: list[int] = []
    results = run_in_processes(_square, [(2,), (3,), (4,)], 2, events.append, forward=_positive)
    assert results == [4, 9, 16]
    assert sorted(events) == [2, 3, 4]
