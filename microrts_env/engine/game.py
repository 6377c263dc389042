"""The standard MicroRTS game loop (docs/rules.md, "The game loop") over a :class:`GameState`: :class:`Game` plays
it cycle by cycle from Python or whole in one compiled call (:func:`play`), both through the one cycle of :mod:`.loop`.
"""

from __future__ import annotations

from .._jit import kernel
from ..validation import checked_integer
from . import layout as L
from .abstraction import set_abstract_action
from .loop import give_orders, issue_orders, jump_to, next_cycle, quiet_end
from .rules import cycle, game_over, winner
from .scenario import Scenario
from .state import GameState, State


def policy_id(name: str) -> int:
    """The ``layout.P_*`` code of a policy name (``rush``, ``hold``, ``idle``, ``external``, ``raw``, ``focus``, or
    a MicroRTS AI's class name, ``layout.FULL_GAME_AIS``: ``PassiveAI`` is ``idle``)."""
    try:
        return L.POLICY_NAMES.index(L.POLICY_ALIASES.get(name, name))
    except ValueError:
        names = ", ".join(L.POLICY_NAMES[: L.P_WORKER_RUSH] + L.FULL_GAME_AIS)
        raise ValueError(f"unknown policy {name!r}; expected one of {names}") from None


@kernel
def play(s: State, p0: int, p1: int, max_cycles: int) -> bool:
    """Run the loop (:mod:`.loop`) until game over or ``time == max_cycles``; returns whether the game ended by game
    over. Stretches of cycles in which nobody can act and nothing completes are jumped over (they change nothing)."""
    glob = s.glob
    over = False
    while not over and glob[L.G_TIME] < max_cycles:
        t_next = next_cycle(s)
        end = quiet_end(s, t_next, max_cycles)
        if end >= 0:
            jump_to(s, end)
            continue
        issue_orders(s, t_next, p0, p1)
        over = cycle(s)
    return over


@kernel
def play_entry(s: tuple, p0: int, p1: int, max_cycles: int) -> bool:
    """:func:`play` as Python calls it: the ``State`` given as the plain tuple of its arrays, named again here
    (numba types a plain tuple of arrays in its C fast path, a named tuple in Python)."""
    return play(State(*s), p0, p1, max_cycles)


class Game:
    """One game between two scripted policies (or an external controller for a player).

    Args:
        scenario: the layout.
        p0, p1: policy names: ``rush``, ``hold``, ``idle``, ``focus``, ``external`` (abstract actions set by the
            caller, then translated by the abstraction layer), ``raw`` (unit actions set with :meth:`set_actions`),
            or a MicroRTS AI by class name, which plays the full game (harvests, trains, builds): ``PassiveAI``,
            the AbstractionLayerAI strategies ``WorkerRush``, ``LightRush``, ``HeavyRush``, ``RangedRush``,
            ``WorkerDefense``, ``LightDefense``, ``HeavyDefense``, ``RangedDefense`` (``engine.strategies``) and
            the random AIs ``RandomBiasedAI``, ``RandomBiasedSingleUnitAI``, ``RandomAI`` (``engine.random_ai``).
        max_cycles: the cycle cap (MicroRTS stops when ``time == max_cycles``; a time-out has winner -1); by default
            the episode's, ``microrts_env.envs.spec.MAX_CYCLES``.
        seed: seed of the engine's generator (v3 damage, CANCEL_RANDOM, the random AIs' draws); ``None`` for fresh
            entropy.
        pathfinder: ``astar`` (MicroRTS ``AStarPathFinding``, default) or ``bfs``.
        fog: partial observability for player 0's targeting and features (see ``GameState.from_scenario``).
        rng: the engine's generator: ``fast`` (xoshiro128**, ``microrts_env.engine.prng``; the default) or ``java``
            (MicroRTS's own draws from ``java.util.Random(seed)`` and ``java.util.Random(seed + 1)``, and the random
            AIs' from ``util.Sampler``'s ``java.util.Random(seed + 2)`` and their own ``java.util.Random(seed + 3 +
            p)``: the games of the Java engine seeded by the convention of the reference traces;
            ``microrts_env.engine.jrandom``).
    """

    def __init__(
        self,
        scenario: Scenario,
        p0: str = "rush",
        p1: str = "rush",
        max_cycles: int | None = None,
        seed: int | None = None,
        pathfinder: str = "astar",
        fog: bool = False,
        rng: str = "fast",
    ) -> None:
        if max_cycles is None:  # the episode default, EpisodeSpec's: read from the floor above when a game is made
            from ..envs.spec import MAX_CYCLES

            max_cycles = MAX_CYCLES
        self.policies = (policy_id(p0), policy_id(p1))
        self.max_cycles = checked_integer(max_cycles, 0, "max_cycles must be a non-negative integer")
        self.state = GameState.from_scenario(scenario, seed=seed, pathfinder=pathfinder, fog=fog, rng=rng)
        self.over = False

    def reset(self, seed: int | None = None) -> Game:
        """Restart from the scenario's initial state with a fresh seed."""
        self.state.reset(seed)
        self.over = False
        return self

    def set_actions(self, player: int, actions: list[tuple[int, int, int, int, int]]) -> None:
        """Set the PlayerAction of a ``raw`` player for the next :meth:`give_orders`: tuples ``(unit index,
        action type, param, x, y)`` with ``layout.A_*`` types (``param`` = direction or wait duration, ``x, y`` =
        attacked cell; ``x`` = the produced type id for a PRODUCE). Units left out stay idle; ``issueSafe``
        replaces illegal actions by NONE."""
        s = self.state
        if player not in (0, 1):
            raise ValueError(f"player must be 0 or 1, got {player!r}")
        for k, (u, atype, param, x, y) in enumerate(actions):
            if not 0 <= u < len(s.units) or s.units[u, L.U_PLAYER] != player:
                raise ValueError(f"unit {u} is not a unit of player {player}")
            if atype not in range(len(L.ACTION_NAMES)):
                raise ValueError(
                    f"action type {atype} is not one of "
                    + ", ".join(f"{name}({k})" for k, name in enumerate(L.ACTION_NAMES))
                )
            s.pa[player, k] = (u, atype, param, x, y)
        s.glob[L.G_PA_N + player] = len(actions)

    # ---- abstract actions for ``external`` players (AbstractionLayerAI.attack / idle / move) -------------------
    def attack(self, u: int, target: int) -> None:
        """Give unit ``u`` the abstract action Attack(``target``) (both unit indices)."""
        set_abstract_action(self.state.arrays, u, L.AA_ATTACK, target, 0)

    def idle(self, u: int) -> None:
        """Give unit ``u`` MicroRTS's Idle abstract action (attack an enemy in range, never move)."""
        set_abstract_action(self.state.arrays, u, L.AA_IDLE, -1, 0)

    def move_near(self, u: int, target: int, sq_range: int = 1) -> None:
        """Give unit ``u`` the abstract action MoveNear(``target``): path to a cell within ``sq_range`` (squared
        Euclidean distance) of the target's cell, one step per idle decision."""
        set_abstract_action(self.state.arrays, u, L.AA_MOVE_NEAR, target, sq_range)

    @property
    def done(self) -> bool:
        """Game over, or the cycle cap reached."""
        return self.over or self.state.time >= self.max_cycles

    def give_orders(self) -> None:
        """Both players decide on the current state and their orders are issued (no time passes)."""
        s = self.state
        give_orders(s.arrays, self.policies[0], self.policies[1])

    def cycle(self) -> bool:
        """Advance one cycle; returns game over."""
        s = self.state
        self.over = bool(cycle(s.arrays))
        return self.over

    def run(self) -> Game:
        """Play to the end in one compiled call."""
        s = self.state
        self.over = bool(play_entry(tuple(s.arrays), self.policies[0], self.policies[1], self.max_cycles))
        return self

    def winner(self) -> int:
        """0 or 1, or -1 for a draw or a time-out (also while the game is running)."""
        return int(winner(self.state.arrays))

    def game_over(self) -> bool:
        """Whether at most one player owns units."""
        return bool(game_over(self.state.arrays))
