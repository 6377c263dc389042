"""MicroRTS-faithful tactical combat: the engine, scenarios, and trace recording."""

from .game import Game
from .scenario import Scenario, ScenarioError, UnitSpec
from .state import GameState

__all__ = ["Game", "GameState", "Scenario", "ScenarioError", "UnitSpec"]
