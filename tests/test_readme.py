"""The Python examples of README.md and of the guides in docs/ run as written (in a temporary working directory),
and print the numbers their ``# 1 314 25``-style comments show (integers or decimals, space-separated); README.md's
test command is the one CI runs and the one the other pages give."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [
    (page.relative_to(ROOT).as_posix(), i, code)
    for page in PAGES
    for i, code in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.DOTALL))
]


@pytest.mark.parametrize("page,index,code", BLOCKS, ids=[f"{page}:block{i}" for page, i, _ in BLOCKS])
def test_example_runs(page, index, code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    exec(compile(code, f"{page} (python block {index})", "exec"), {"__name__": "__docs_example__"})
    out = capsys.readouterr().out
    shown = re.findall(r"# ((?:-?\d+(?:\.\d+)? )+-?\d+(?:\.\d+)?)$", code, flags=re.MULTILINE)  # numbers in comments
    for expected in shown:
        assert expected in out


def test_ci_runs_the_readme_test_command_verbatim():
    """.ci/run ends with README.md's second command, and CONTRIBUTING.md and docs/index.md give the same one."""
    commands = re.search(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.DOTALL)
    assert commands is not None
    test_command = commands.group(1).splitlines()[1]
    assert "pytest" in test_command
    assert (ROOT / ".ci" / "run").read_text().rstrip("\n").splitlines()[-1] == test_command
    for page in ("CONTRIBUTING.md", "docs/index.md"):
        assert test_command in (ROOT / page).read_text(), page
