"""A study's sessions as `.npz` files for the `imitation` library: one file per session.

Each file holds the session's world as a tabular model and its games as state-id
trajectories padded to the horizon (`engine.imitation_data` documents every array), so MCE
IRL and BC run in imitation's own virtual environment on exactly what this project learns
from: games the demonstrator excluded are left out, as the learner leaves them out. A file
that cannot be read, or whose games the world could not produce, is listed and skipped.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from engine.errors import DemonstrationError
from engine.imitation_data import imitation_arrays, save_arrays
from engine.session.errors import SessionError
from engine.session.export_write import ExportError, write_files
from engine.session.store import SessionStore

IMITATION_FOLDER = "imitation"


@dataclass(frozen=True)
class ImitationExport:
    """Per session id its arrays, and the files skipped (path, reason)."""

    arrays: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    skipped: list[tuple[Path, str]] = field(default_factory=list)


def imitation_export(folder: Path | str) -> ImitationExport:
    """Read every session file of `folder` into its arrays (SessionError if no folder)."""
    from engine.session.export import session_files

    folder = Path(folder).expanduser()
    if not folder.is_dir():
        raise SessionError(f"the sessions folder {folder} does not exist or is not a folder")
    store = SessionStore(folder)
    result = ImitationExport()
    for path in session_files(folder):
        try:
            session = store.load(path)
            games = [demo for demo in session.demonstrations if not demo.excluded]
            if not games:
                result.skipped.append((path, "no games to learn from"))
                continue
            result.arrays[session.id] = imitation_arrays(session.world.to_config(), games)
        except SessionError as error:
            reason = f"{error.field}: {error.problem}" if error.field else error.problem
            result.skipped.append((path, reason))
        except (OSError, ValueError, OverflowError, DemonstrationError) as error:
            result.skipped.append((path, str(error) or type(error).__name__))
    return result


def write_imitation(export: ImitationExport, out: Path | str, *, force: bool = False) -> list[Path]:
    """Write `imitation/<session id>.npz` under `out` for each session; the paths written.

    The same rules as the tables (`write_files`): atomic, owner-only, no link followed, an
    existing file replaced only with `force`, and nothing written when no file was usable.
    """
    if not export.arrays and export.skipped:
        raise ExportError(
            f"none of the {len(export.skipped)} session files could be exported, so nothing "
            f"was written (what {out} holds was left as it is)"
        )

    def writer(arrays: dict[str, np.ndarray]) -> Callable[[IO[bytes]], None]:
        def write(stream: IO[bytes]) -> None:
            save_arrays(stream, arrays)

        return write

    files = {
        f"{IMITATION_FOLDER}/{session_id}.npz": writer(arrays)
        for session_id, arrays in sorted(export.arrays.items())
    }
    return write_files(out, files, force=force)
