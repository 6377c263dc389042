"""A griffe extension for the API reference: the docstrings' Sphinx-style inline roles (``:class:`Game```,
``:func:`.rules.cycle```, ``:mod:`microrts_env.trace```) become mkdocs-autorefs cross-references, and an RST
literal-block marker (a paragraph ending in ``::``) becomes a plain colon.

A role's target is resolved as Python would in the docstring's scope (a leading dot: relative to the enclosing
module or package; ``~``: show the last name only). The reference is optional: a target the site does not render
(a private helper, a third-party name) shows as code without a link instead of failing ``mkdocs build --strict``.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|obj|exc):`(~?)([A-Za-z0-9_.]+)(?:\(\))?`")
LITERAL_MARKER = re.compile(r"::\n\n")


def _package_of(obj: griffe.Object) -> griffe.Object:
    """The package a leading dot means in ``obj``'s docstring: its module's, or the module itself when it is a
    package's ``__init__``."""
    while not obj.is_module and obj.parent is not None:
        obj = obj.parent
    return obj if obj.is_init_module or obj.parent is None else obj.parent


def resolve(obj: griffe.Object, target: str) -> str:
    """The dotted path of ``target`` as written in ``obj``'s docstring (unresolvable names are returned as given)."""
    if target.startswith("."):
        base = _package_of(obj)
        rest = target.lstrip(".")
        for _ in range(len(target) - len(rest) - 1):
            base = base.parent or base
        return f"{base.path}.{rest}" if rest else base.path
    head, _, tail = target.partition(".")
    try:
        path = obj.resolve(head)
    except (griffe.NameResolutionError, AttributeError):
        return target
    return f"{path}.{tail}" if tail else path


def rewrite(obj: griffe.Object, text: str) -> str:
    """``text`` with every role replaced by an optional cross-reference and every ``::`` marker by ``:``."""

    def reference(match: re.Match[str]) -> str:
        short, target = match.group(1), match.group(2)
        shown = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        return f'<autoref identifier="{resolve(obj, target)}" optional><code>{shown}</code></autoref>'

    return LITERAL_MARKER.sub(":\n\n", ROLE.sub(reference, text))


class SphinxRoles(griffe.Extension):
    """Rewrites every docstring of the loaded packages once their object trees are complete."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        for obj in _walk(pkg):
            if obj.docstring is not None:
                obj.docstring.value = rewrite(obj, obj.docstring.value)


def _walk(obj: griffe.Object):
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _walk(member)
