"""Moved modules keep their old names for one release: the same module, with a warning."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

from fallenv._deprecated import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_name_warns_and_is_the_new_module(old):
    code = (
        "import importlib, warnings\n"
        "warnings.simplefilter('error', DeprecationWarning)\n"
        "import fallenv\n"
        "try:\n"
        f"    importlib.import_module({old!r})\n"
        "except DeprecationWarning as w:\n"
        "    print('warned:', w)\n"
        "warnings.simplefilter('ignore')\n"
        f"print(importlib.import_module({old!r}) is importlib.import_module({MOVED[old]!r}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = out.stdout.splitlines()
    assert lines[0].startswith("warned:") and MOVED[old] in lines[0], out.stdout
    assert lines[-1] == "True"


def test_every_new_module_exists():
    for new in MOVED.values():
        importlib.import_module(new)
