"""Fixtures of the study tests: a small study in a temporary folder."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from study_helpers import small_settings

from engine.study import Study


@pytest.fixture(scope="session", autouse=True)
def cheap_codes() -> Iterator[None]:
    """New studies here stretch codes with scrypt n = 2**4 instead of 2**13: the cost is
    stored with the hashes and read back by every check, so the code path is the same and
    the property tests' hundreds of adds take milliseconds (`test_a_new_study_uses_the_
    real_cost` checks the default)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("engine.study.codes.SCRYPT_N", 2**4)
        yield


@pytest.fixture
def study(tmp_path: Path) -> Study:
    """A new study with the three conditions and no participants."""
    return Study.create(tmp_path / "study", small_settings())
