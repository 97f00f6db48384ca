"""Hypothesis profiles, the quick tier's marker, and a check that no test writes into the checkout.

- Hypothesis: the default profile, ``gate``, is derandomized (no example database), so a run of
  the README's test command is reproducible: it fails only when the code changes.
  ``FALLENV_HYPOTHESIS=explore`` draws fresh examples every run (with
  ``FALLENV_STABILITY_SCALE`` for more of them); commit each counterexample it finds as an
  ``@example`` of its test.
- ``@pytest.mark.slow``: left out of the quick tier (``python -m pytest -q -m "not slow"``), run
  by the full suite (the README's test command).
- Every file under the checkout (but the interpreter's and tools' caches) is listed before the
  session and after it; a test that created, changed or removed one fails the session. Run
  folders that existed before the session are not listed: a training run of the user's may be
  writing into one while the tests run (a new run folder or cache under ``runs/`` still fails).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("gate", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("FALLENV_HYPOTHESIS", "gate"))

CHECKOUT = Path(__file__).resolve().parent.parent
_NOT_OURS = {".git", ".venv", "venv", "__pycache__", ".pytest_cache", ".ruff_cache",
             ".hypothesis"}  # fmt: skip
"""Folders of git, virtual environments and the tools' caches: not the tests' to keep clean."""


def _files(root: Path, skip: frozenset[Path] = frozenset()) -> dict[str, tuple[int, int]]:
    """(size, mtime in ns) of every file under ``root`` but those in ``_NOT_OURS`` folders and
    in the folders ``skip``."""
    found = {}
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d not in _NOT_OURS and not d.endswith(".egg-info")
                   and Path(folder) / d not in skip]  # fmt: skip
        for name in names:
            path = Path(folder) / name
            try:
                st = path.stat()
            except OSError:
                continue
            found[str(path.relative_to(root))] = (st.st_size, st.st_mtime_ns)
    return found


@pytest.fixture(scope="session", autouse=True)
def checkout_untouched():
    """Fails the session if a test wrote into the checkout (outputs go to tmp_path)."""
    runs = CHECKOUT / "runs"
    existing = frozenset(p for p in runs.iterdir() if p.is_dir()) if runs.is_dir() else frozenset()
    before = _files(CHECKOUT, existing)
    yield
    after = _files(CHECKOUT, existing)
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert not changed, (
        f"tests wrote into the checkout (or it was edited during the run): {changed[:20]}"
    )
