"""The documentation: the MkDocs site builds with ``--strict`` (every cross-reference and link resolves), every
public module has an API page, and the user-facing pages stay guides (README.md at most 250 lines, no internal
issue numbers), and the code cites only specs the repository holds (docs/). The Python examples of README.md and
docs/*.md are run by tests/test_readme.py."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]
PACKAGES = ("microrts_env", "bt_gp", "experiments")
USER_PAGES = [
    ROOT / "README.md",
    ROOT / "CONTRIBUTING.md",
    *sorted((ROOT / "docs").glob("*.md")),
    *sorted((ROOT / "docs").glob("api/*.md")),
    *sorted((ROOT / "docs" / "results").glob("*/README.md")),
]


def test_site_builds_strictly(tmp_path):
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")  # mkdocstrings reads the sources of this checkout (mkdocs.yml)
    command = [
        sys.executable,
        "-m",
        "mkdocs",
        "build",
        "--strict",
        "--quiet",
        "-f",
        str(ROOT / "mkdocs.yml"),
        "-d",
        str(tmp_path / "site"),
    ]
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "envs" / "index.html").read_text()
    assert 'id="microrts_env.envs.parallel.TacticalParallelEnv"' in api  # the docstrings were rendered
    assert ":class:`" not in api  # Sphinx roles became cross-references


def public_modules() -> set[str]:
    found = set()
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            if not any(p.startswith("_") for p in parts):
                found.add(".".join(parts))
    return found


def test_every_public_module_has_an_api_page():
    directives = {
        m
        for page in (ROOT / "docs" / "api").glob("*.md")
        for m in re.findall(r"^::: ([\w.]+)", page.read_text(), flags=re.MULTILINE)
    }
    missing = sorted(public_modules() - directives)
    assert not missing, f"add '::: NAME' lines to the subpackage's page under docs/api/ for: {', '.join(missing)}"


def test_user_pages_are_guides():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 250
    for page in USER_PAGES:
        text = page.read_text()
        found = re.search(r"\bissues? #?\d+|#\d{1,4}\b", text, flags=re.IGNORECASE)
        assert not found, f"{page}: an internal issue number"


def test_sphinx_roles_resolve_as_python_would():
    import griffe

    spec = importlib.util.spec_from_file_location("sphinx_roles", ROOT / "docs" / "_ext" / "sphinx_roles.py")
    roles = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(roles)
    pkg = griffe.load("microrts_env", search_paths=[str(ROOT)])
    assert roles.resolve(pkg["engine"], ".layout") == "microrts_env.engine.layout"  # a package's own dot
    assert roles.resolve(pkg["engine.game"], ".rules") == "microrts_env.engine.rules"  # a module's package
    assert roles.resolve(pkg["envs.parallel"], "..engine") == "microrts_env.engine"
    spec_class = pkg["envs.spec.EpisodeSpec"]
    assert roles.resolve(spec_class, "Scenario") == "microrts_env.engine.scenario.Scenario"  # an imported name
    env = pkg["envs.parallel.TacticalParallelEnv"]
    assert roles.resolve(env, "trace_lines") == "microrts_env.envs.parallel.TacticalParallelEnv.trace_lines"
    assert roles.resolve(env, "nowhere.x") == "nowhere.x"
    text = roles.rewrite(env, "See :class:`~microrts_env.engine.game.Game` and :func:`nowhere()`::\n\n    code")
    assert text == (
        'See <autoref identifier="microrts_env.engine.game.Game" optional><code>Game</code></autoref> '
        'and <autoref identifier="nowhere" optional><code>nowhere</code></autoref>:\n\n    code'
    )


SOURCE_SUFFIXES = {".py", ".java", ".js", ".html", ".css", ".toml"}
OUTSIDE_SPECS = re.compile(r"\b(?:DESIGN|RULES|TRACE_FORMAT)\.md\b|\.\./shared\b")
DOCS_PAGE = re.compile(r"\bdocs/[\w./-]+\.md\b")


def _sources(folders: tuple[str, ...]) -> list[Path]:
    this_file = Path(__file__).resolve()
    return [
        path
        for folder in folders
        for path in sorted((ROOT / folder).rglob("*"))
        if path.suffix in SOURCE_SUFFIXES and path.is_file() and path.resolve() != this_file
    ]


def test_the_code_cites_no_spec_outside_the_repository():
    """Docstrings and comments cite the specs in docs/ (rules.md, trace-format.md, ...), not notes the package
    does not contain."""
    found = [
        f"{path.relative_to(ROOT)}:{n}: {match.group(0)}"
        for path in _sources((*PACKAGES, "tests", "examples"))
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        for match in OUTSIDE_SPECS.finditer(line)
    ]
    assert not found, "cite the matching page of docs/ instead:\n" + "\n".join(found)


def test_every_docs_page_the_code_cites_exists():
    cited = {
        (match.group(0), path.relative_to(ROOT))
        for path in _sources((*PACKAGES, "tests", "examples"))
        for match in DOCS_PAGE.finditer(path.read_text(encoding="utf-8"))
    }
    assert cited  # the code does cite its specs
    missing = sorted(f"{source}: {page}" for page, source in cited if not (ROOT / page).is_file())
    assert not missing, "cited pages that do not exist:\n" + "\n".join(missing)
