"""The interactive replay page: one self-contained HTML file (script, style and data inline, no network request)
that replays a trace (docs/trace-format.md) on a canvas, optionally with a behaviour-tree panel and per-unit reward
terms supplied by the caller (``experiments.commands.replay`` adds them for an evolved BT; this module knows nothing of
BTs beyond the payload below).

The page exposes ``window.replay`` with ``cycles`` (the trace's last time T: cycles 0..T can be shown, T being the
final state), ``seek(t)``, ``play()``, ``pause()``, ``step(n)`` and ``current()`` ->
``{cycle, units: [{id, player, type, x, y, hp}], decisions: [{unit_id, nodes, status, gate}]}``.

Payload of the optional panels (plain JSON-able values):

* ``bt``: ``{"tree": str, "gate": bool, "kind": str (optional, default "tabular"), "nodes": [{"label": str,
  "depth": int, "kind": "control" | "condition" | "actuator"}, ...] (prefix order), "decisions": [{"cycle": t,
  "unit_id": id, "nodes": [node indices in tick order], "status": [the status name each returned], "gate":
  [{"node", "key", "outcome", "q_sel", "theta", "status"}, ...]}, ...]}``; ``cycle`` is the trace line whose
  orders the tick issued; ``q_sel`` is the nominated key's value as the gate of that ``kind`` reads it (a Q-table
  entry for ``tabular``, the Q-network's output for ``dqn``, the policy's probability for ``actor_critic``) and
  ``theta`` the threshold it was held to. ``current().decisions[].gate`` entries also carry the ``kind``.
* ``rewards``: ``{"names": [term names], "units": [{"unit_id": id, "agent": name, "terms": rows}]}`` where
  ``rows[t]`` are the terms received on reaching cycle ``t`` (``len(rows) == cycles + 1``, row 0 zeros).

Encoding (what makes a 3000-cycle episode small): unit states are delta-encoded, a frame lists only the units
whose state changed and the ids that disappeared; strings (types, actions, keys, outcomes) are indices into
tables; reward terms are stored as change points (a value holds until the next one).
"""

from __future__ import annotations

import html
import json
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from typing import Any, TypedDict, Unpack

from ..envs.rewards import f_base as eq8


class PageError(ValueError):
    """The input of :func:`replay_page` is not a usable trace or panel payload (the message says why)."""


class _Table:
    """Strings to small indices (``None`` -> -1), in first-seen order."""

    def __init__(self, initial: Sequence[str] = ()) -> None:
        self.names: list[str] = list(initial)

    def __call__(self, name: str | None) -> int:
        if name is None:
            return -1
        if name not in self.names:
            self.names.append(name)
        return self.names.index(name)


def _unit_state(u: Mapping[str, Any], acts: _Table, aas: _Table, dirs: _Table, reasons: _Table) -> list:
    """``[x, y, hp, act, a, b, start, end, aa, tgt, replaced]``: ``a``/``b`` are the wait duration, the move
    direction (an index) or the attacked cell, -1 where absent."""
    act = u.get("act")
    a = b = -1
    if act == "wait":
        a = u.get("dur", -1)
    elif act == "move":
        a = dirs(u.get("dir"))
    elif "tx" in u:
        a, b = u["tx"], u["ty"]
    return [
        u["x"],
        u["y"],
        u["hp"],
        acts(act),
        a,
        b,
        u.get("start", -1),
        u.get("end", -1),
        aas(u.get("aa")),
        u.get("tgt", -1),
        reasons(u.get("replaced")),
    ]


def _split(lines: Iterable[Mapping[str, Any]]) -> tuple[dict, list[Mapping], dict | None]:
    header, cycles, summary = None, [], None
    for obj in lines:
        if "scenario" in obj:
            header = obj["scenario"]
        elif obj.get("summary"):
            summary = dict(obj)
        elif "t" in obj and "units" in obj:
            cycles.append(obj)
        else:
            raise PageError(f"not a trace line: {json.dumps(obj)[:80]}")
    if header is None:
        raise PageError('the trace has no header line ({"scenario": ...})')
    if not cycles:
        raise PageError("the trace has no cycle line")
    for k, line in enumerate(cycles):
        if line["t"] != k:
            raise PageError(f"cycle lines must run t = 0, 1, 2, ...; line {k + 1} has t = {line['t']}")
    return header, cycles, summary


def _board(header: dict, cycles: list[Mapping]) -> dict:
    """Unit table, delta-encoded frames, attack events and the running F_base of Blue."""
    acts, aas, dirs, reasons, types = _Table(), _Table(), _Table(), _Table(), _Table()
    units: dict[int, list] = {}
    for u in header.get("units", []):
        units[u["id"]] = [u["id"], u["p"], types(u["type"]), u["hp"]]
    frames, events, f_base = [], [], []
    prev: dict[int, list] = {}
    damage = [0, 0]
    for line in cycles:
        now = {}
        for u in line["units"]:
            row = units.setdefault(u["id"], [u["id"], u["p"], types(u["type"]), u["hp"]])
            row[3] = max(row[3], u["hp"])
            now[u["id"]] = _unit_state(u, acts, aas, dirs, reasons)
        changed = [[i] + s for i, s in now.items() if prev.get(i) != s]
        gone = [i for i in prev if i not in now]
        frames.append([changed, gone] if gone else ([changed] if changed else []))
        attacks = []
        for e in line.get("events", []):
            if e.get("ev") != "attack":
                continue
            hit = e.get("victim") is not None
            attacks.append([e["by"], e["at"][0], e["at"][1], e["victim"] if hit else -1, e.get("dmg", 0) if hit else 0])
            if hit and e["vp"] != e["p"] and e["p"] in (0, 1):
                damage[e["p"]] += e["hp_before"] - max(e["hp_after"], 0)  # hp actually removed
        if attacks:
            events.append([line["t"], attacks])
        hp = [0, 0]
        for u in line["units"]:
            if u["p"] in (0, 1):
                hp[u["p"]] += u["hp"]
        f_base.append(eq8(hp[0], hp[1], damage[0], damage[1]))
        prev = now
    return {
        "units": list(units.values()),
        "frames": frames,
        "events": events,
        "fbase": f_base,
        "tables": {
            "types": types.names,
            "acts": acts.names,
            "aas": aas.names,
            "dirs": dirs.names,
            "reasons": reasons.names,
        },
    }


def _change_points(values: Sequence[float]) -> list[float]:
    """``[t0, v0, t1, v1, ...]``: the cycles where a series changes value (rounded to 5 decimals) and the value."""
    out: list[float] = []
    last = None
    for t, v in enumerate(values):
        v = round(float(v), 5)
        if v != last:
            out += [t, v]
            last = v
    return out


def _rewards(rewards: Mapping[str, Any], cycles: int) -> dict:
    names = list(rewards["names"])
    units = []
    for u in rewards["units"]:
        rows = [list(r) for r in u["terms"]]
        if len(rows) != cycles + 1 or any(len(r) != len(names) for r in rows):
            raise PageError(
                f"rewards of unit {u['unit_id']}: expected {cycles + 1} rows of {len(names)} terms, got "
                f"{len(rows)} rows"
            )
        units.append([u["unit_id"], u["agent"], [_change_points([r[k] for r in rows]) for k in range(len(names))]])
    return {"names": names, "units": units}


def _bt(bt: Mapping[str, Any], cycles: int) -> dict:
    statuses, keys, outcomes = _Table(("success", "failure", "running")), _Table(), _Table()
    nodes = bt["nodes"]
    ticks = []
    for d in bt["decisions"]:
        if not 0 <= d["cycle"] <= cycles:
            raise PageError(f"a decision at cycle {d['cycle']} lies outside the trace (0..{cycles})")
        bad = [n for n in d["nodes"] + [g["node"] for g in d["gate"]] if not 0 <= n < len(nodes)]
        if bad or len(d["status"]) != len(d["nodes"]):
            raise PageError(
                f"decision of unit {d['unit_id']} at cycle {d['cycle']} does not fit the tree ({len(nodes)} nodes)"
            )
        flat = [x for n, s in zip(d["nodes"], d["status"], strict=True) for x in (n, statuses(s))]
        gate = [
            [
                g["node"],
                keys(g["key"]),
                outcomes(g["outcome"]),
                round(g["q_sel"], 4),
                round(g["theta"], 4),
                statuses(g["status"]),
            ]
            for g in d["gate"]
        ]
        ticks.append([d["cycle"], d["unit_id"], flat, gate])
    return {
        "tree": bt["tree"],
        "gate": bool(bt["gate"]),
        "kind": str(bt.get("kind", "tabular")),
        "nodes": [[n["depth"], n["label"], n["kind"]] for n in nodes],
        "ticks": ticks,
        "tables": {"statuses": statuses.names, "keys": keys.names, "outcomes": outcomes.names},
    }


class Panels(TypedDict, total=False):
    """The optional arguments of :func:`page_data` and :func:`replay_page`: the panels (payloads in the module
    docstring) and the page's title (default ``"MicroRTS replay"``)."""

    bt: Mapping[str, Any] | None
    rewards: Mapping[str, Any] | None
    title: str


def page_data(
    lines: Iterable[Mapping[str, Any]],
    bt: Mapping[str, Any] | None = None,
    rewards: Mapping[str, Any] | None = None,
    title: str = "MicroRTS replay",
) -> dict:
    """The page's data object (what :func:`replay_page` embeds) from trace objects and the optional panels."""
    header, cycles, summary = _split(lines)
    last = len(cycles) - 1
    data: dict[str, Any] = {
        "v": 1,
        "title": title,
        "w": header["w"],
        "h": header["h"],
        "walls": header.get("walls", []),
        "cycles": last,
        "summary": summary,
        "header": {k: header[k] for k in ("p0", "p1", "utt", "max_cycles", "seed", "map") if k in header},
    }
    data.update(_board(header, cycles))
    try:
        if rewards is not None:
            data["rewards"] = _rewards(rewards, last)
        if bt is not None:
            data["bt"] = _bt(bt, last)
    except (KeyError, TypeError) as e:
        raise PageError(f"malformed panel payload: missing or wrong field {e}") from e
    return data


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def replay_page(lines: Iterable[Mapping[str, Any]], **panels: Unpack[Panels]) -> str:
    """One self-contained HTML page replaying the trace objects ``lines`` (header, cycle lines with the final one,
    optional summary), with a BT panel and reward chart when ``bt`` / ``rewards`` are given and the page's
    ``title`` (the :class:`Panels` of :func:`page_data`; module docstring)."""
    data = page_data(lines, **panels)
    script = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
    page = _asset("replay.html")
    for key, value in (
        ("TITLE", html.escape(data["title"])),
        ("STYLE", _asset("replay.css")),
        ("DATA", script),
        ("SCRIPT", _asset("replay.js")),
    ):
        page = page.replace(f"/*@{key}@*/", value, 1)
    return page
