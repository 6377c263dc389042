"""The static checks configured in pyproject.toml, run as CI runs them from the repository root: ``ruff check``,
``ruff format --check`` and ``mypy`` (both packages; strict's flags on the modules users call). Each test fails with
the tool's own report, and skips only when the tool is not installed (the ``test`` extra installs both)."""

from __future__ import annotations

import ast
import dataclasses
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from microrts_env import EpisodeSpec

ROOT = Path(__file__).parents[1]


def _check(module: str, *args: str) -> None:
    """Run ``python -m module args`` from the repository root; fail with its output unless it exits 0."""
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} is not installed (pip install -e '.[test]')")
    r = subprocess.run([sys.executable, "-m", module, *args], cwd=ROOT, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        pytest.fail(f"{module} {' '.join(args)} exited {r.returncode}:\n{r.stdout}{r.stderr}", pytrace=False)


def test_ruff_check():
    _check("ruff", "check", "--no-cache", ".")


def test_ruff_format():
    _check("ruff", "format", "--check", "--no-cache", ".")


@pytest.mark.slow
def test_mypy():
    _check("mypy")  # the files and per-module settings are [tool.mypy]'s


def test_the_constructor_mypy_sees_takes_the_spec_fields():
    """``EpisodeSpec`` declares the types its generated ``__init__`` accepts (a scenario name or path, any sequence of
    opponents) in an ``if TYPE_CHECKING`` block; it must name every field, in order."""
    source = (ROOT / "microrts_env" / "envs" / "spec.py").read_text()
    spec = next(n for n in ast.walk(ast.parse(source)) if isinstance(n, ast.ClassDef) and n.name == "EpisodeSpec")
    init = next(n for n in ast.walk(spec) if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    names = [a.arg for a in init.args.args[1:] + init.args.kwonlyargs]
    assert names == [f.name for f in dataclasses.fields(EpisodeSpec)]
