"""The shape of the code (docs/architecture.md): the import layers, the types, and the rules a
grep can keep: only the factory knows the rig kinds, only the CLI knows the flags."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO

PACKAGE = REPO / "hsagait"


def tool(name: str, *args: str) -> subprocess.CompletedProcess[str]:
    exe = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if exe is None:
        pytest.fail(f"{name} is not installed: pip install -e '.[test]'")
    return subprocess.run([exe, *args], cwd=REPO, capture_output=True, text=True, check=False)


def test_import_layers_hold():
    """The import-linter contracts in pyproject.toml: layers, and no device below the factory."""
    result = tool("lint-imports")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 kept, 0 broken" in result.stdout


def test_mypy_is_clean():
    """mypy, strict as configured in pyproject.toml (see the comment there)."""
    result = tool("mypy")
    assert result.returncode == 0, result.stdout + result.stderr


def _python_files(exclude: tuple[str, ...] = ()) -> list[Path]:
    return [
        p
        for p in sorted(PACKAGE.rglob("*.py"))
        if not any(p.relative_to(REPO).as_posix().startswith(e) for e in exclude)
    ]


KIND_COMPARISON = re.compile(
    r"""(==|!=|\bis\b|\bin\b)\s*\(?\s*["'](sim|hsabot)["']|["'](sim|hsabot)["']\s*(==|!=)"""
)


def test_only_the_factory_compares_rig_kinds():
    found = [
        f"{path.relative_to(REPO)}:{n}: {line.strip()}"
        for path in _python_files(exclude=("hsagait/factory.py",))
        for n, line in enumerate(path.read_text().splitlines(), start=1)
        if KIND_COMPARISON.search(line)
    ]
    assert not found, "\n".join(found)


# The host build of the firmware (hsagait/hardware/virtual.py) and the Rerun viewer that
# hsagait/view.py starts, or tells the user to start, take flags of their own.
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]+")


def test_only_the_cli_names_command_line_flags():
    found = [
        f"{path.relative_to(REPO)}:{n}: {line.strip()}"
        for path in _python_files(
            exclude=("hsagait/cli/", "hsagait/hardware/virtual.py", "hsagait/view.py")
        )
        for n, line in enumerate(path.read_text().splitlines(), start=1)
        if FLAG.search(line)
    ]
    assert not found, "\n".join(found)


def test_the_search_command_module_stays_thin():
    lines = (PACKAGE / "cli" / "search.py").read_text().count("\n")
    assert lines < 300, f"hsagait/cli/search.py has {lines} lines; policy belongs in hsagait.search"
