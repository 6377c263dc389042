"""The DEAP primitive set of behaviour trees and the ``creator`` classes.

``gp.compile(tree, make_pset())`` of an individual returns its BT string (the primitives build strings), which is
what the simulator-side code (``bt_gp.trees.nodes``) runs; ``gp.PrimitiveTree.from_string(text, pset)`` reads one back.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable, Sequence
from typing import Any

from deap import base, creator, gp

from .trees.nodes import ARITY, CODE_OF, CONTROLS, FULLGAME_TERMINALS, NAMES, TERMINALS, height, to_string


def _control(name: str, arity: int):
    def build(*children: str) -> str:
        return f"{name}({', '.join(children)})"

    build.__name__ = name
    rule = "first child that does not fail" if "Selector" in name else "first child that does not succeed"
    build.__doc__ = f"{name}: returns its {rule}"
    return build


PRIMITIVE_TERMINALS = {"paper": TERMINALS, "fullgame": FULLGAME_TERMINALS}
"""The terminals of each primitive set (``Config.primitives``)."""


def make_pset(primitives: str = "paper") -> gp.PrimitiveSet:
    """Selector2/3 and Sequence2/3 as primitives; as terminals ACE, ACB, MTCA, IDLE, CFE, CFA, CFB (``"paper"``),
    and with ``"fullgame"`` also HARVEST, TRAIN_WORKER, TRAIN_LIGHT, TRAIN_HEAVY, TRAIN_RANGED, BUILD_BARRACKS,
    BUILD_BASE, HAS_RES, HAS_BARRACKS, ENEMY_STRONGER (``bt_gp.fullgame``)."""
    if primitives not in PRIMITIVE_TERMINALS:
        raise ValueError(f"primitives must be one of {', '.join(map(repr, PRIMITIVE_TERMINALS))}, got {primitives!r}")
    pset = gp.PrimitiveSet("BT", 0)
    for name in CONTROLS:
        arity = ARITY[NAMES.index(name)]
        pset.addPrimitive(_control(name, arity), arity, name=name)
    for name in PRIMITIVE_TERMINALS[primitives]:
        pset.addTerminal(name, name=name)
    return pset


_SHARED = frozenset(("evaluation", "q_table", "_codes", "_height"))  # ScoredTree attributes copies share
_FITNESS_COPY = base.Fitness.__deepcopy__
_MUTATORS = (
    "__delitem__",
    "__iadd__",
    "__imul__",
    "append",
    "extend",
    "insert",
    "pop",
    "remove",
    "reverse",
    "sort",
    "clear",
)  # the other list methods that change a tree's nodes


class ScoredTree(gp.PrimitiveTree):
    """A ``PrimitiveTree`` made cheap for the evolution loop, for DEAP's operators and ``staticLimit``.

    Copies (``copy.deepcopy``, DEAP's ``toolbox.clone``) share the immutable node objects, as
    ``PrimitiveTree.__deepcopy__`` does, and also this tree's ``evaluation`` (a plain-data dict of scores that is
    replaced, never mutated) and ``q_table`` (the Lamarckian arm's final Q-table, an immutable tuple; a crossover or
    mutation child is a modified clone of its first parent, so it carries that parent's), and they copy the fitness
    without the ``creator`` machinery. The prefix node codes are computed once and kept up to date by the subtree
    replacements of DEAP's operators (any other change of the nodes forgets them); the height (which ``staticLimit``
    asks of every child) is computed from them by a compiled kernel, once per version of the tree; ``str`` builds
    the DEAP string from them."""

    _codes: bytes | None = None
    _height: int | None = None

    def __deepcopy__(self, memo: dict) -> Any:
        new = list.__new__(type(self))
        list.extend(new, self[:])  # from an exact list: extend's fast path
        attrs = new.__dict__
        for key, value in self.__dict__.items():
            if key in _SHARED:
                attrs[key] = value
            elif getattr(type(value), "__deepcopy__", None) is _FITNESS_COPY:  # what it does, without its __init__
                attrs[key] = fitness = object.__new__(type(value))
                fitness.wvalues = value.wvalues
            else:  # an attribute a user added
                attrs[key] = copy.deepcopy(value, memo)
        return new

    def clone(self) -> ScoredTree:
        """``copy.deepcopy(self)`` (``toolbox.clone``), without the ``copy`` module's bookkeeping."""
        return self.__deepcopy__({})

    def codes(self) -> bytes:
        """The prefix node codes of the tree, one byte each (``bytes(nodes.parse(str(tree)))``, without the
        string)."""
        codes = self._codes
        if codes is None:
            codes = self.__dict__["_codes"] = _codes_of(self)
        return codes

    @property
    def height(self) -> int:
        """Depth of the deepest node (a lone terminal: 0), as ``PrimitiveTree.height``."""
        h = self._height
        if h is None:
            h = self.__dict__["_height"] = height(self.codes())
        return h

    def __str__(self) -> str:
        return to_string(self.codes())

    def __setitem__(self, key: int | slice, val: Any) -> None:
        """``PrimitiveTree.__setitem__`` (which checks that a subtree replaces a subtree), keeping the codes up to
        date through the subtree replacements of DEAP's operators (``tree[begin:end] = subtree``)."""
        codes = self._codes
        gp.PrimitiveTree.__setitem__(self, key, val)
        attrs = self.__dict__
        attrs.pop("_height", None)
        if (
            codes is not None
            and type(key) is slice
            and key.step is None
            and key.stop is not None
            and 0 <= key.start <= key.stop
        ):
            attrs["_codes"] = codes[: key.start] + _codes_of(val) + codes[key.stop :]
        else:
            attrs.pop("_codes", None)


def _codes_of(nodes: Sequence[Any]) -> bytes:
    return bytes([CODE_OF[node.name] for node in nodes])


def _forgetting(method: Callable) -> Callable:
    """``method`` of a tree, forgetting the tree's node codes and height first."""

    @functools.wraps(method)
    def changed(self: ScoredTree, *args: Any, **kwargs: Any) -> Any:
        attrs = self.__dict__
        attrs.pop("_codes", None)
        attrs.pop("_height", None)
        return method(self, *args, **kwargs)

    return changed


for _name in _MUTATORS:
    setattr(ScoredTree, _name, _forgetting(getattr(gp.PrimitiveTree, _name)))


def ensure_creator_classes() -> tuple[type, type[ScoredTree]]:
    """``creator.FitnessBT`` (maximise one value) and ``creator.BTIndividual`` (a :class:`ScoredTree` with it,
    ``evaluation`` and ``q_table`` None until evaluated)."""
    if not hasattr(creator, "FitnessBT"):
        creator.create("FitnessBT", base.Fitness, weights=(1.0,))
    if not hasattr(creator, "BTIndividual"):
        creator.create("BTIndividual", ScoredTree, fitness=creator.FitnessBT, evaluation=None, q_table=None)
    return creator.FitnessBT, creator.BTIndividual


ensure_creator_classes()  # at import, as DEAP asks: a process started by "spawn" unpickles individuals by these names
