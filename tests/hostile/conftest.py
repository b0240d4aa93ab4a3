"""Fixtures of the hostile-input tests (issue 12): the fault helpers on the import path."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "faults"))  # fault_helpers
