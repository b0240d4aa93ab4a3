"""Fixtures of the study tests: a small study in a temporary folder."""

from __future__ import annotations

from pathlib import Path

import pytest
from study_helpers import small_settings

from engine.study import Study


@pytest.fixture
def study(tmp_path: Path) -> Study:
    """A new study with the three conditions and no participants."""
    return Study.create(tmp_path / "study", small_settings())
