"""`study serve`'s settings, without a browser: the plain-HTTP warning, refused arguments,
and the page's own files (every one listed exists and is served from the package)."""

from __future__ import annotations

from pathlib import Path

import pytest

from wumpus_tui.study_serve import STATIC_FILES, host_warning, is_loopback, run_serve


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "::1", "127.0.0.2"])
def test_loopback_hosts_get_no_warning(host: str):
    assert is_loopback(host) and host_warning(host) is None


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.20", "study.example.org", "::"])
def test_other_hosts_are_warned_of_plain_http(host: str):
    warning = host_warning(host)
    assert warning is not None and "plain HTTP" in warning and host in warning


@pytest.mark.parametrize(
    ("port", "cap", "named"),
    [(0, 8, "--port"), (70000, 8, "--port"), (8000, 0, "--max-participants")],
)
def test_bad_arguments_are_refused_by_name(tmp_path: Path, port: int, cap: int, named: str):
    with pytest.raises(ValueError, match=named):
        run_serve(tmp_path, "127.0.0.1", port, cap)


def test_every_listed_file_exists_and_none_is_outside_the_package():
    import textual_serve

    import wumpus_tui

    roots = (Path(textual_serve.__file__).parent, Path(wumpus_tui.__file__).parent)
    for name, (path, content_type) in STATIC_FILES.items():
        assert path.is_file(), name
        assert any(path.resolve().is_relative_to(root.resolve()) for root in roots), name
        assert "/" in content_type
