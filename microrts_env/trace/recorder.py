"""The trace recorder: a game played by the engine, written in the JSONL format of the reference traces
(docs/trace-format.md): a header (:func:`trace_header`), one line per cycle and the final line (:class:`TraceWriter`), a
summary; :func:`record` plays a game and yields them, :func:`write_trace` writes them."""

from __future__ import annotations

import inspect
import json
from collections.abc import Iterable, Iterator
from typing import IO, Any

import numpy as np

from ..engine import layout as L
from ..engine.game import Game
from ..engine.rules import assignment_eta
from ..engine.scenario import Scenario
from ..envs.spec import MAX_CYCLES

GAME_DEFAULTS: dict[str, Any] = {name: p.default for name, p in inspect.signature(Game).parameters.items()} | {
    "max_cycles": MAX_CYCLES  # Game's None: the episode default
}
""":class:`Game`'s arguments and their defaults: the recorder's and the CLI's defaults are the engine's."""


def _dumps(obj: Any) -> str:
    return json.dumps(obj, separators=(",", ":"))


def _action_fields(atype: int, param: int, x: int, y: int) -> dict[str, Any]:
    d: dict[str, Any] = {"act": L.ACTION_NAMES[atype]}
    if atype == L.A_NONE:
        d["dur"] = param
    elif atype == L.A_ATTACK:
        d["tx"], d["ty"] = x, y
    else:  # move, harvest, return, produce
        d["dir"] = L.DIRECTION_NAMES[param]
        if atype == L.A_PRODUCE:
            d["ptype"] = L.TYPE_NAMES[x]
    return d


def _abstract_fields(units: np.ndarray, u: np.ndarray) -> dict[str, Any]:
    """The fields of unit row ``u``'s abstract action besides its name (docs/trace-format.md)."""
    aa = int(u[L.U_AA_TYPE])
    if aa in (L.AA_ATTACK, L.AA_MOVE_NEAR):
        return {"tgt": int(units[u[L.U_AA_TARGET], L.U_ID])}
    if aa == L.AA_HARVEST:
        return {"tgt": int(units[u[L.U_AA_TARGET], L.U_ID]), "base": int(units[u[L.U_AA_BASE], L.U_ID])}
    if aa == L.AA_TRAIN:
        return {"train": L.TYPE_NAMES[u[L.U_AA_UTYPE]]}
    if aa == L.AA_BUILD:
        return {"build": L.TYPE_NAMES[u[L.U_AA_UTYPE]], "bx": int(u[L.U_AA_X]), "by": int(u[L.U_AA_Y])}
    return {}


class TraceWriter:
    """Turns a :class:`Game` into trace lines. ``abstraction`` says whether each player's controller is an
    AbstractionLayerAI (then its units carry ``aa``/``tgt``), as rush, hold and external controllers are; neutral
    units (Resources) always carry ``"aa": null``. A game with an economy (the header's ``economy``) writes the
    full-game fields: the players' resources ``res`` on every line and each unit's ``r``."""

    def __init__(self, game: Game, header: dict[str, Any]) -> None:
        self.game = game
        self.header = header
        self.economy = bool(header["scenario"].get("economy"))
        self.abstraction = tuple(
            p in (L.P_RUSH, L.P_HOLD, L.P_FOCUS, L.P_EXTERNAL) or L.P_WORKER_RUSH <= p <= L.P_RANGED_DEFENSE
            for p in game.policies
        )
        self._positions = self._snapshot()
        self._events: list[dict[str, Any]] = []

    def _snapshot(self) -> dict[int, tuple[int, int]]:
        u = self.game.state.units
        return {int(i): (int(u[i, L.U_X]), int(u[i, L.U_Y])) for i in self.game.state.alive()}

    def unit(self, i: int, final: bool = False) -> dict[str, Any]:
        """The trace object of unit ``i`` at the current time."""
        s = self.game.state
        u = s.units[i]
        d: dict[str, Any] = {
            "id": int(u[L.U_ID]),
            "p": int(u[L.U_PLAYER]),
            "type": L.TYPE_NAMES[u[L.U_TYPE]],
            "x": int(u[L.U_X]),
            "y": int(u[L.U_Y]),
            "hp": int(u[L.U_HP]),
        }
        if self.economy:
            d["r"] = int(u[L.U_RES])
        atype = int(u[L.U_A_TYPE])
        if atype == L.A_IDLE:
            d["act"] = None
        else:
            d.update(_action_fields(atype, int(u[L.U_A_PARAM]), int(u[L.U_A_X]), int(u[L.U_A_Y])))
            start = int(u[L.U_A_START])
            d["start"] = start
            d["end"] = start + int(assignment_eta(s.arrays, i))
        if not final and u[L.U_I_TIME] == s.time:
            d["intent"] = _action_fields(int(u[L.U_I_TYPE]), int(u[L.U_I_PARAM]), int(u[L.U_I_X]), int(u[L.U_I_Y]))
            d["replaced"] = L.REPLACED_NAMES[u[L.U_I_REASON]]
        if u[L.U_PLAYER] < 0:
            d["aa"] = None
        elif self.abstraction[u[L.U_PLAYER]]:
            aa = int(u[L.U_AA_TYPE])
            d["aa"] = L.AA_NAMES[aa]
            d.update(_abstract_fields(s.units, u))
        return d

    def cycle_line(self, final: bool = False) -> dict[str, Any]:
        """The line of the current time (after its orders were issued), with the events that led to it."""
        s = self.game.state
        line: dict[str, Any] = {"t": s.time}
        if final:
            line["final"] = True
        if self.economy:
            line["res"] = s.tally(L.G_RES)
        line["units"] = [self.unit(int(i), final) for i in s.alive()]
        line["events"] = self._events
        return line

    def after_cycle(self) -> None:
        """Collect the events of the cycle that just ran (attacks in engine order, then the units produced in
        creation order, then moves in list order)."""
        s = self.game.state
        u = s.units
        events: list[dict[str, Any]] = []
        for k in range(int(s.glob[L.G_N_EVENTS])):
            e = s.events[k]
            by = int(e[L.E_BY])
            ev: dict[str, Any] = {
                "ev": "attack",
                "by": int(u[by, L.U_ID]),
                "p": int(u[by, L.U_PLAYER]),
                "at": [int(e[L.E_X]), int(e[L.E_Y])],
                "attacker_alive": bool(e[L.E_ATTACKER_ALIVE]),
            }
            v = int(e[L.E_VICTIM])
            if v < 0:
                ev["victim"] = None
            else:
                ev.update(
                    {
                        "victim": int(u[v, L.U_ID]),
                        "vp": int(u[v, L.U_PLAYER]),
                        "vtype": L.TYPE_NAMES[u[v, L.U_TYPE]],
                        "hp_before": int(e[L.E_HP_BEFORE]),
                        "hp_after": int(e[L.E_HP_AFTER]),
                        "dmg": int(e[L.E_DMG]),
                        "killed": bool(e[L.E_HP_AFTER] <= 0),
                    }
                )
            events.append(ev)
        n = int(s.glob[L.G_N])
        for i in range(n - int(s.glob[L.G_N_PRODUCED]), n):
            events.append(
                {
                    "ev": "produce",
                    "by": int(u[u[i, L.U_BY], L.U_ID]),
                    "unit": int(u[i, L.U_ID]),
                    "type": L.TYPE_NAMES[u[i, L.U_TYPE]],
                    "at": [int(u[i, L.U_X]), int(u[i, L.U_Y])],
                }
            )
        now = self._snapshot()
        for i, pos in now.items():
            before = self._positions.get(i)
            if before is not None and before != pos:
                events.append({"ev": "move", "id": int(u[i, L.U_ID]), "from": list(before), "to": list(pos)})
        self._positions = now
        self._events = events

    def summary(self) -> dict[str, Any]:
        """The closing summary line; arrays are ``[player 0, player 1]``."""
        s = self.game.state
        u = s.units[: int(s.glob[L.G_N])]
        alive = u[:, L.U_ALIVE] == 1
        taken = [int((u[:, L.U_HP0] - np.where(alive, u[:, L.U_HP], 0))[u[:, L.U_PLAYER] == p].sum()) for p in (0, 1)]
        out = {
            "summary": True,
            "cycles": s.time,
            "gameover": self.game.over,
            "winner": self.game.winner(),
            "hp": [s.team_hp(0), s.team_hp(1)],
            "units_alive": [int((alive & (u[:, L.U_PLAYER] == p)).sum()) for p in (0, 1)],
            "damage_dealt": s.tally(L.G_DAMAGE),
            "damage_dealt_raw": s.tally(L.G_DAMAGE_RAW),
            "damage_taken": taken,
            "attacks_completed": s.tally(L.G_ATTACKS),
            "attacks_hit": s.tally(L.G_HITS),
            "attacks_completed_by_dead_attacker": s.tally(L.G_DEAD_ATTACKS),
            "kills": s.tally(L.G_KILLS),
            "friendly_fire_hits": s.tally(L.G_FRIENDLY),
            "intended_moves_cancelled": s.tally(L.G_CANCELLED),
            "intents_replaced_other": s.tally(L.G_ILLEGAL),
        }
        if self.economy:
            out["res"] = s.tally(L.G_RES)
            out["produced"] = s.tally(L.G_PRODUCED)
        return out


def trace_header(
    scenario: Scenario, p0: str, p1: str, pf: str, max_cycles: int, seed: int | None, rng: str = "fast"
) -> dict:
    """The ``{"scenario": ...}`` header object of docs/trace-format.md. A seed there means MicroRTS's seeded
    ``java.util.Random`` draws; a seeded game of the fast generator says so with ``"rng": "fast"``."""
    h: dict[str, Any] = {
        "w": scenario.width,
        "h": scenario.height,
        "utt": scenario.utt_version,
        "conflict": scenario.conflict,
        "p0": p0,
        "p1": p1,
        "pf": pf,
        "max_cycles": max_cycles,
        "seed": -1 if seed is None else seed,
    }
    if seed is not None and rng == "fast":
        h["rng"] = rng
    if scenario.map_file is not None:
        h["map"] = scenario.map_file
    economy = p0 in L.FULL_GAME_AIS or p1 in L.FULL_GAME_AIS
    if economy:
        h["economy"] = True
        h["res"] = list(scenario.resources)
    h["units"] = [
        {"id": uid, "p": u.player, "type": u.type, "x": u.x, "y": u.y, "hp": hp}
        | ({"r": u.resources} if economy else {})
        for u, uid, hp in zip(scenario.units, scenario.unit_ids(), scenario.unit_hp(), strict=True)
    ]
    if scenario.walls:
        h["walls"] = [list(w) for w in scenario.walls]
    return {"scenario": h}


def record(
    scenario: Scenario,
    p0: str = GAME_DEFAULTS["p0"],
    p1: str = GAME_DEFAULTS["p1"],
    max_cycles: int = GAME_DEFAULTS["max_cycles"],
    seed: int | None = None,
    pathfinder: str = GAME_DEFAULTS["pathfinder"],
    rng: str = GAME_DEFAULTS["rng"],
) -> Iterator[dict[str, Any]]:
    """Play a game and yield its trace objects: header, one line per cycle, the final line, the summary.
    The arguments are :class:`Game`'s (a trace header has no field for its ``fog``); ``rng`` is the engine's
    generator: ``java`` plays the seeded games of the Java engine."""
    game = Game(scenario, p0, p1, max_cycles, seed, pathfinder, rng=rng)
    writer = TraceWriter(game, trace_header(scenario, p0, p1, pathfinder, max_cycles, seed, rng))
    yield writer.header
    while not game.done:
        game.give_orders()
        yield writer.cycle_line()
        game.cycle()
        writer.after_cycle()
    yield writer.cycle_line(final=True)
    yield writer.summary()


def write_trace(lines: Iterable[dict[str, Any]], out: IO[str]) -> None:
    """Write trace objects as JSONL (compact separators, as the reference traces)."""
    for obj in lines:
        out.write(_dumps(obj) + "\n")
