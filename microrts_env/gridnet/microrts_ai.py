"""gym-microrts' ``microrts_ai`` names for the engine's MicroRTS AIs (docs/gridnet.md).

As in gym-microrts 0.4.3 (``gym_microrts/microrts_ai.py``), each name is a function of a unit-type table that
makes the AI, passed uncalled in ``ai2s``: ``MicroRTSGridModeVecEnv(..., ai2s=[microrts_ai.workerRushAI])``. Here
the function returns the AI's Java class name (``layout.FULL_GAME_AIS``), which the env plays with the engine's
port of that class; the table argument is accepted and ignored (the env's maps use MicroRTS's original table).
``randomAI`` is ``RandomBiasedSingleUnitAI``, as there.
"""

from __future__ import annotations

from collections.abc import Callable

from ..engine.layout import FULL_GAME_AIS

__all__ = [
    "AI_CLASSES",
    "heavyDefenseAI",
    "heavyRushAI",
    "lightDefenseAI",
    "lightRushAI",
    "passiveAI",
    "randomAI",
    "randomBiasedAI",
    "rangedDefenseAI",
    "rangedRushAI",
    "workerDefenseAI",
    "workerRushAI",
]

AI_CLASSES: dict[str, str] = {
    "passiveAI": "PassiveAI",
    "randomAI": "RandomBiasedSingleUnitAI",
    "randomBiasedAI": "RandomBiasedAI",
    "workerRushAI": "WorkerRush",
    "lightRushAI": "LightRush",
    "heavyRushAI": "HeavyRush",
    "rangedRushAI": "RangedRush",
    "workerDefenseAI": "WorkerDefense",
    "lightDefenseAI": "LightDefense",
    "heavyDefenseAI": "HeavyDefense",
    "rangedDefenseAI": "RangedDefense",
}
"""gym-microrts' name of each AI -> the Java class it makes (one of ``layout.FULL_GAME_AIS``)."""

assert set(AI_CLASSES.values()) <= set(FULL_GAME_AIS)


def _maker(name: str) -> Callable[..., str]:
    java_class = AI_CLASSES[name]

    def make(utt: object = None) -> str:
        return java_class

    make.__name__ = make.__qualname__ = name
    make.__doc__ = f"gym-microrts' ``{name}``: MicroRTS's ``{java_class}`` (returns its class name)."
    return make


passiveAI = _maker("passiveAI")
randomAI = _maker("randomAI")
randomBiasedAI = _maker("randomBiasedAI")
workerRushAI = _maker("workerRushAI")
lightRushAI = _maker("lightRushAI")
heavyRushAI = _maker("heavyRushAI")
rangedRushAI = _maker("rangedRushAI")
workerDefenseAI = _maker("workerDefenseAI")
lightDefenseAI = _maker("lightDefenseAI")
heavyDefenseAI = _maker("heavyDefenseAI")
rangedDefenseAI = _maker("rangedDefenseAI")
