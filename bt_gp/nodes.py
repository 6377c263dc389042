"""Behaviour-tree nodes, the compiled (prefix int array) form, DEAP-string parsing and export.

Node codes (prefix order, one int per node):

| code | name | kind | arity |
|---|---|---|---|
| 0-3 | ACE, ACB, MTCA, IDLE | actuators (= the env's tactical action ids) | 0 |
| 4-6 | CFE, CFA, CFB | conditions | 0 |
| 7, 8 | Selector2, Selector3 | control: first child that does not fail | 2, 3 |
| 9, 10 | Sequence2, Sequence3 | control: first child that does not succeed | 2, 3 |

A tree is written as its DEAP string, e.g. ``Selector2(Sequence2(CFE, ACE), MTCA)``.
"""

from __future__ import annotations

import re
from typing import Sequence

import numpy as np

from microrts_env._jit import kernel

ACE, ACB, MTCA, IDLE, CFE, CFA, CFB, SEL2, SEL3, SEQ2, SEQ3 = range(11)
NAMES = ("ACE", "ACB", "MTCA", "IDLE", "CFE", "CFA", "CFB", "Selector2", "Selector3", "Sequence2", "Sequence3")
ARITY = (0, 0, 0, 0, 0, 0, 0, 2, 3, 2, 3)
ACTUATORS = ("ACE", "ACB", "MTCA", "IDLE")
CONDITIONS = ("CFE", "CFA", "CFB")
TERMINALS = ACTUATORS + CONDITIONS
CONTROLS = ("Selector2", "Selector3", "Sequence2", "Sequence3")
DESCRIPTIONS = {
    "ACE": "attack the closest enemy unit", "ACB": "attack the closest enemy building",
    "MTCA": "move toward the closest ally", "IDLE": "idle (attack an enemy in range)",
    "CFE": "an enemy unit exists?", "CFA": "an ally within distance 2?", "CFB": "an enemy building exists?",
}
# Q-learning keys in the paper's Table 1 order (the gate's action set)
KEYS = ("ACE", "ACB", "MTCA", "CFE", "CFA", "CFB", "IDLE")
KEY_OF_CODE = (0, 1, 2, 6, 3, 4, 5, -1, -1, -1, -1)  # node code -> key, -1 for controls

_TOKEN = re.compile(r"\s*(?:([A-Za-z_][A-Za-z0-9_]*|[(),])|(\S))")  # a token, or (group 2) a bad character
CODE_OF = {name: code for code, name in enumerate(NAMES)}
_NODE, _OPEN, _AFTER_CHILD, _END = range(4)  # what the parser expects next: a node, "(", "," or ")", nothing


class BTSyntaxError(ValueError):
    """A behaviour-tree string is malformed (the message says where)."""


def parse(text: str) -> list[int]:
    """Node codes, in prefix order, of a DEAP-style BT string (``Selector2(CFE, ACE)``); one pass over the tokens
    with an explicit stack of the open control nodes."""
    if not isinstance(text, str):
        raise BTSyntaxError(f"a BT string is required, got {type(text).__name__}")
    codes: list[int] = []
    open_nodes: list[list] = []  # [children still expected, code, position] per open control node
    expect = _NODE
    for m in _TOKEN.finditer(text):
        token, bad = m.groups()
        if bad is not None:
            raise BTSyntaxError(f"unexpected character {bad!r} at position {m.start(2)} in {text!r}")
        at = m.start(1)
        if expect == _OPEN:
            if token != "(":
                _, code, start = open_nodes[-1]
                raise BTSyntaxError(f"{NAMES[code]} at position {start} needs {ARITY[code]} children in parentheses")
            expect = _NODE
        elif expect == _NODE:
            code = CODE_OF.get(token)
            if code is None:
                if token in "(),":
                    raise BTSyntaxError(f"expected a BT node at position {at}, found {token!r} in {text!r}")
                raise BTSyntaxError(f"unknown BT node {token!r} at position {at}; expected one of {', '.join(NAMES)}")
            codes.append(code)
            if ARITY[code]:
                open_nodes.append([ARITY[code], code, at])
                expect = _OPEN
            else:
                expect = _AFTER_CHILD if open_nodes else _END
        elif expect == _AFTER_CHILD:
            node = open_nodes[-1]
            node[0] -= 1
            left, code, start = node
            if token == "," and left > 0:
                expect = _NODE
            elif token == ")" and left == 0:
                open_nodes.pop()
                expect = _AFTER_CHILD if open_nodes else _END
            elif token == ",":
                raise BTSyntaxError(f"{NAMES[code]} at position {start} takes exactly {ARITY[code]} children in "
                                    f"{text!r}")
            else:
                raise BTSyntaxError(f"{NAMES[code]} at position {start} needs {ARITY[code]} children, found "
                                    f"{ARITY[code] - left} in {text!r}")
        else:
            raise BTSyntaxError(f"trailing text after the tree at position {at} in {text!r}")
    if expect != _END:
        if not open_nodes:
            raise BTSyntaxError(f"unexpected end of BT string {text!r}")
        left, code, start = open_nodes[-1]
        found = ARITY[code] - left + (1 if expect == _AFTER_CHILD else 0)
        raise BTSyntaxError(f"{NAMES[code]} at position {start} needs {ARITY[code]} children, found {found} in "
                            f"{text!r}")
    return codes


NODE, NEXT, LEFT, LOGROW = 2, 3, 4, 5  # compiled-tree rows of the tick's scratch stack


def compile_tree(tree: str | Sequence[int]) -> np.ndarray:
    """The compiled form ``int64[6, n]`` of a BT string or of its prefix node codes (:func:`parse`): row 0 node
    codes in prefix order, row 1 the index just past each node's subtree (so a control node's children start at
    ``i + 1`` and follow each other via row 1); rows 2-5 are the scratch stack of ``gate.tick`` (kept in the tree so
    that ticking allocates nothing). A code list that is not exactly one tree raises BTSyntaxError."""
    codes = np.array(parse(tree), dtype=np.int64) if isinstance(tree, str) else _checked_codes(tree)
    out = np.zeros((6, len(codes)), dtype=np.int64)
    out[0] = codes
    bad = _subtree_ends(codes, out, np.empty(len(codes), dtype=np.int64))
    if bad >= 0:
        raise BTSyntaxError(f"node {bad} ({NAMES[codes[bad]]}) lacks children in the code list {codes.tolist()}")
    if bad == _NOT_ONE_TREE:
        raise BTSyntaxError(f"the code list {codes.tolist()} is not exactly one tree")
    return out


_NOT_ONE_TREE = -2


@kernel
def _subtree_ends(codes: np.ndarray, out: np.ndarray, stack: np.ndarray) -> int:
    """``out[1, i]`` = the index just past node i's subtree, for valid node ``codes`` in prefix order (``stack``
    int64[len(codes)] scratch); returns -1, or the index of the rightmost node that lacks children, or
    ``_NOT_ONE_TREE`` when the codes are several trees or none."""
    sp = 0  # stack[:sp]: ends of the subtrees to the right, the nearest on top
    for i in range(codes.shape[0] - 1, -1, -1):
        arity = ARITY[codes[i]]
        if sp < arity:
            return i
        end = i + 1
        for _ in range(arity):  # the last child's subtree ends where this node's does
            sp -= 1
            end = stack[sp]
        out[1, i] = end
        stack[sp] = end
        sp += 1
    return -1 if sp == 1 else _NOT_ONE_TREE


def _checked_codes(codes: Sequence[int]) -> np.ndarray:
    """``codes`` as an int64 array, or BTSyntaxError unless it is a flat sequence of node codes."""
    arr = np.asarray(codes)
    if arr.size == 0:
        return np.zeros(0, dtype=np.int64)
    if arr.ndim != 1 or arr.dtype.kind not in "iu" or arr.min() < 0 or arr.max() >= len(NAMES):
        raise BTSyntaxError(f"{codes!r} is not a list of node codes (integers 0-{len(NAMES) - 1})")
    return arr.astype(np.int64)


def to_string(codes: list[int]) -> str:
    """The DEAP string of a prefix code list (inverse of :func:`parse`)."""
    out: list[str] = []

    def walk(i: int) -> int:
        out.append(NAMES[codes[i]])
        j = i + 1
        if ARITY[codes[i]]:
            out.append("(")
            for k in range(ARITY[codes[i]]):
                if k:
                    out.append(", ")
                j = walk(j)
            out.append(")")
        return j

    walk(0)
    return "".join(out)


def _edges(codes: list[int]) -> list[tuple[int, int]]:
    edges: list[tuple[int, int]] = []

    def walk(i: int) -> int:
        j = i + 1
        for _ in range(ARITY[codes[i]]):
            edges.append((i, j))
            j = walk(j)
        return j

    walk(0)
    return edges


def _label(code: int) -> str:
    name = NAMES[code]
    if name.startswith("Selector"):
        return "? Selector"
    if name.startswith("Sequence"):
        return "-> Sequence"
    return f"{name}: {DESCRIPTIONS[name]}"


def to_text(text: str) -> str:
    """An indented outline of the tree, one node per line (``?`` Selector, ``->`` Sequence)."""
    codes = parse(text)
    lines: list[str] = []

    def walk(i: int, depth: int) -> int:
        lines.append("  " * depth + _label(codes[i]))
        j = i + 1
        for _ in range(ARITY[codes[i]]):
            j = walk(j, depth + 1)
        return j

    walk(0, 0)
    return "\n".join(lines)


def to_dot(text: str, name: str = "BT") -> str:
    """Graphviz DOT source of the tree (controls as boxes, conditions as ellipses, actuators as rounded boxes)."""
    codes = parse(text)
    lines = [f"digraph {name} {{", "  node [fontname=Helvetica];"]
    for i, c in enumerate(codes):
        shape = "box" if ARITY[c] else ("ellipse" if NAMES[c] in CONDITIONS else "box, style=rounded")
        lines.append(f'  n{i} [label="{_label(c)}", shape={shape}];')
    lines += [f"  n{a} -> n{b};" for a, b in _edges(codes)]
    lines.append("}")
    return "\n".join(lines)


def to_mermaid(text: str) -> str:
    """Mermaid ``flowchart TD`` source of the tree."""
    codes = parse(text)
    lines = ["flowchart TD"]
    for i, c in enumerate(codes):
        label = _label(c).replace('"', "'")
        lines.append(f'  n{i}["{label}"]' if ARITY[c] or NAMES[c] in ACTUATORS else f'  n{i}{{"{label}"}}')
    lines += [f"  n{a} --> n{b}" for a, b in _edges(codes)]
    return "\n".join(lines)


def size_and_height(text: str) -> tuple[int, int]:
    """Number of nodes and height (a lone terminal has height 0, as DEAP counts)."""
    codes = parse(text)

    def walk(i: int) -> tuple[int, int]:
        j, h = i + 1, 0
        for _ in range(ARITY[codes[i]]):
            j, hc = walk(j)
            h = max(h, hc + 1)
        return j, h

    return len(codes), walk(0)[1]
