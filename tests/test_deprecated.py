"""Moved modules keep their old names for one release: the same module, with a warning."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import pytest

from fallenv._deprecated import MOVED


@pytest.mark.slow
def test_every_old_module_name_warns_and_is_the_new_module():
    """In a fresh interpreter (where no old name was imported yet), each old name warns once
    and gives the new module itself."""
    code = (
        "import importlib, json, warnings\n"
        "import fallenv\n"
        "from fallenv._deprecated import MOVED\n"
        "seen = {}\n"
        "for old, new in sorted(MOVED.items()):\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        warnings.simplefilter('always')\n"
        "        module = importlib.import_module(old)\n"
        "    warned = [str(w.message) for w in caught if w.category is DeprecationWarning]\n"
        "    seen[old] = [module is importlib.import_module(new), warned]\n"
        "print(json.dumps(seen))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    seen = json.loads(out.stdout.splitlines()[-1])
    assert set(seen) == set(MOVED)
    for old, (same, warned) in seen.items():
        assert same, old
        assert any(MOVED[old] in w and old in w for w in warned), (old, warned)


def test_every_new_module_exists():
    for new in MOVED.values():
        importlib.import_module(new)
