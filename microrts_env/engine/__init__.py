"""The MicroRTS engine: the combat rules of MicroRTS over a few packed numpy arrays, written once in the subset of
Python that numba compiles.

Modules: :mod:`.layout` (every row and column of the arrays), :mod:`.utt` (unit-type tables), :mod:`.scenario`
(initial layouts), :mod:`.state` (the game state), :mod:`.rules` (``issueSafe`` / ``issue`` / ``cycle``),
:mod:`.pathfinding` (A*, BFS), :mod:`.abstraction` (AbstractionLayerAI and the tactical policies),
:mod:`.reservations` (what a deciding player sees as taken), :mod:`.economy` (Harvest, Train, Build),
:mod:`.strategies` (MicroRTS's scripted AIs, every policy's getAction), :mod:`.loop` (one cycle of the game loop,
for every loop that drives the engine), :mod:`.game` (the game loop), :mod:`.prng`
and :mod:`.seedseq` (the engine's fast PRNG and NumPy-exact seeding), :mod:`.jrandom` (``java.util.Random``
exactly, MicroRTS's own draws under ``rng="java"``).
"""

from .game import Game
from .scenario import Scenario, ScenarioError, UnitSpec
from .state import GameState, State

__all__ = ["Game", "GameState", "Scenario", "ScenarioError", "State", "UnitSpec"]
