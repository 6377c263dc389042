"""The DEAP primitive set of behaviour trees and the ``creator`` classes.

``gp.compile(tree, make_pset())`` of an individual returns its BT string (the primitives build strings), which is
what the simulator-side code (``bt_gp.nodes``) runs; ``gp.PrimitiveTree.from_string(text, pset)`` reads one back.
"""

from __future__ import annotations

import copy
from typing import Any

from deap import base, creator, gp

from .nodes import ARITY, CODE_OF, CONTROLS, NAMES, TERMINALS

_ARITY = {name: ARITY[code] for name, code in CODE_OF.items()}


def _control(name: str, arity: int):
    def build(*children: str) -> str:
        return f"{name}({', '.join(children)})"

    build.__name__ = name
    rule = "first child that does not fail" if "Selector" in name else "first child that does not succeed"
    build.__doc__ = f"{name}: returns its {rule}"
    return build


def make_pset() -> gp.PrimitiveSet:
    """Selector2/3 and Sequence2/3 as primitives; ACE, ACB, MTCA, IDLE, CFE, CFA, CFB as terminals."""
    pset = gp.PrimitiveSet("BT", 0)
    for name in CONTROLS:
        arity = ARITY[NAMES.index(name)]
        pset.addPrimitive(_control(name, arity), arity, name=name)
    for name in TERMINALS:
        pset.addTerminal(name, name=name)
    return pset


_SHARED = ("evaluation", "q_table")  # ScoredTree attributes that copies share


class ScoredTree(gp.PrimitiveTree):
    """A ``PrimitiveTree`` made cheap for the evolution loop: copies share its ``evaluation`` (a plain-data dict of
    scores that is replaced, never mutated) and its ``q_table`` (the Lamarckian arm's final Q-table, an immutable
    tuple) instead of deep-copying them (DEAP clones individuals for every variation and inside ``staticLimit``;
    a crossover or mutation child is a modified clone of its first parent, so it carries that parent's
    ``q_table``), and ``height`` (which ``staticLimit`` asks of every parent and child) skips the
    per-node builtin calls of DEAP's version; both were the largest costs of a generation after the episodes."""

    def __deepcopy__(self, memo: dict) -> Any:
        new = self.__class__(self)  # nodes are immutable and shared, as in PrimitiveTree.__deepcopy__
        for key, value in self.__dict__.items():
            new.__dict__[key] = value if key in _SHARED else copy.deepcopy(value, memo)
        return new

    @property
    def height(self) -> int:
        """Depth of the deepest node (a lone terminal: 0), as ``PrimitiveTree.height``."""
        stack = [0]
        top = 0
        for node in self:
            depth = stack.pop()
            if depth > top:
                top = depth
            arity = _ARITY[node.name]
            if arity:
                stack.extend([depth + 1] * arity)
        return top

    def codes(self) -> list[int]:
        """The prefix node codes of the tree (``nodes.parse(str(tree))``, without the string)."""
        return [CODE_OF[node.name] for node in self]


def ensure_creator_classes() -> tuple[type, type]:
    """``creator.FitnessBT`` (maximise one value) and ``creator.BTIndividual`` (a :class:`ScoredTree` with it,
    ``evaluation`` and ``q_table`` None until evaluated)."""
    if not hasattr(creator, "FitnessBT"):
        creator.create("FitnessBT", base.Fitness, weights=(1.0,))
    if not hasattr(creator, "BTIndividual"):
        creator.create("BTIndividual", ScoredTree, fitness=creator.FitnessBT, evaluation=None, q_table=None)
    return creator.FitnessBT, creator.BTIndividual
