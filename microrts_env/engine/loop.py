"""One cycle of the MicroRTS game loop (docs/rules.md, "The game loop"; docs/architecture.md), written once for
every loop that drives the engine: ``engine.game.play`` (whole games), the env step (``microrts_env.envs.step.step``,
one cycle per step) and the fused evaluator (``bt_gp.evaluation.fused.play_episode``, whole BT episodes).

Every cycle both players decide on the *same* state, then player 0's orders are issued, then player 1's, then
``cycle()`` runs. A loop calls :func:`next_cycle` first (which says whether anybody can act), then, unless it jumps
over a quiet stretch (:func:`quiet_end`), :func:`issue_orders` and ``rules.cycle``; the loops differ only in what
they do between these calls (the env and the fused path apply their agents' actions and snapshot the rewards'
inputs) and over a quiet stretch (the engine and the full-game BT episode jump, :func:`jump_to`; the env steps
through it; the fused path adds its reward tick by tick).
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .layout import G_N_EVENTS, G_N_MOVES, G_N_PRODUCED, G_PA_N, G_TIME, G_UNSETTLED
from .rules import issue_safe, next_event_time
from .state import State
from .strategies import player_action


@kernel
def give_orders(s: State, p0: int, p1: int) -> None:
    """``pa0 = ai0.getAction(0, gs); pa1 = ai1.getAction(1, gs); gs.issueSafe(pa0); gs.issueSafe(pa1)`` with the
    policies ``p0``, ``p1`` (``layout.P_*``). The state counts as settled again unless a full-game AI changes its
    abstract actions (``strategies.player_action``).

    The players are a loop variable, not the constants 0 and 1: numba compiles a kernel called with a constant
    argument for that constant's literal type, so ``player_action(s, 0, p0)`` and ``player_action(s, 1, p1)`` each
    compiled every AI's kernels (the strategies, the path-finders) once more."""
    s.glob[G_UNSETTLED] = 0
    for p in range(2):
        player_action(s, p, p1 if p else p0)
    for p in range(2):
        issue_safe(s, p)


@leaf_kernel
def next_cycle(s: State) -> int:
    """The start of a cycle: ``rules.next_event_time`` (-1 when somebody can act, else the time at which the
    first pending action completes). When nobody can act, ``getAction`` gives both players empty PlayerActions
    and ``issueSafe`` changes nothing, so both PlayerActions are emptied here and :func:`issue_orders` skips the
    players' decisions."""
    t_next = next_event_time(s)
    if t_next >= 0:
        s.glob[G_PA_N] = 0
        s.glob[G_PA_N + 1] = 0
    return t_next


@leaf_kernel
def quiet_end(s: State, t_next: int, max_cycles: int) -> int:
    """Given :func:`next_cycle`'s ``t_next``: -1 when the cycle now may complete something, else the time a loop
    may jump to, ``min(t_next - 1, max_cycles)`` (the cycles ``time .. t_next - 2`` change nothing but the time)."""
    if t_next > s.glob[G_TIME] + 1:
        return min(t_next - 1, max_cycles)
    return -1


@leaf_kernel
def jump_to(s: State, end: int) -> None:
    """Jump over a quiet stretch to ``end`` (:func:`quiet_end`'s): the time moves and no attack is executed (the
    last cycle's ``events`` cleared), all that such a stretch changes."""
    s.glob[G_TIME] = end
    s.glob[G_N_EVENTS] = 0


@leaf_kernel
def issue_orders(s: State, t_next: int, p0: int, p1: int) -> None:
    """Given :func:`next_cycle`'s ``t_next``: both players' orders (:func:`give_orders`) if anybody can act."""
    if t_next < 0:
        give_orders(s, p0, p1)


@leaf_kernel
def changed_units(s: State) -> bool:
    """Whether the last ``cycle()`` changed a unit's cell, hit points or presence on the board as the envs'
    observations, masks and rewards and the gate's contexts read them: it moved a unit, executed an attack or
    produced a unit (``G_N_MOVES``, ``G_N_EVENTS``, ``G_N_PRODUCED``). A harvest or a return changes only
    resources, and a Resource that leaves the board belongs to no player, which none of them reads; so after a
    cycle that changed no unit, what those read of the units is what it was before (the fast paths reuse it)."""
    glob = s.glob
    return glob[G_N_MOVES] > 0 or glob[G_N_EVENTS] > 0 or glob[G_N_PRODUCED] > 0
