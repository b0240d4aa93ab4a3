"""The layer contracts hold (AGENTS.md, DESIGN §2), and no module imports itself in a circle.

`lint-imports` checks the contracts of `pyproject.toml [tool.importlinter]`: engine's layers
(world → model → features → planning/evaluation/simulation → irl → attribution → explanation
→ session → loop), engine never importing textual, rich or the app. The cycle test reads
every import statement of `engine` and `wumpus_tui`, those inside functions included (a lazy
import that goes up a layer is a cycle all the same); imports under `if TYPE_CHECKING:` are
left out, as they never run.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LINT = (
    "import sys; from importlinter.cli import lint_imports_command; "
    "sys.exit(lint_imports_command())"
)


def test_the_import_contracts_hold() -> None:
    pytest.importorskip("importlinter", reason="install the dev extra: pip install -e '.[dev]'")
    result = subprocess.run(
        [sys.executable, "-c", LINT, "--no-cache"],
        cwd=ROOT,  # the checkout's packages, not an installed copy
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout, result.stdout


def _cycles() -> list[tuple[str, ...]]:
    """Every import cycle between modules, each once, as (a, b, ..., a) from its least name."""
    grimp = pytest.importorskip("grimp", reason="install the dev extra: pip install -e '.[dev]'")
    graph = grimp.build_graph(
        "engine", "wumpus_tui", exclude_type_checking_imports=True, cache_dir=None
    )
    found: set[tuple[str, ...]] = set()
    for importer in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(importer):
            back = graph.find_shortest_chain(importer=imported, imported=importer)
            if back is None:
                continue
            loop = (importer, *back)  # importer -> imported -> ... -> importer
            ring = loop[:-1]
            start = ring.index(min(ring))
            found.add((*ring[start:], *ring[:start], ring[start]))
    return sorted(found)


def test_no_module_imports_itself_in_a_circle() -> None:
    cycles = _cycles()
    shown = "\n".join(" -> ".join(cycle) for cycle in cycles)
    assert not cycles, f"import cycles (move the shared code down a layer):\n{shown}"
