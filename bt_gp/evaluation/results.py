"""What evaluating a BT gives: one episode's :class:`EpisodeResult` and an evaluation's :class:`Evaluation` (the
means over its episodes, with the fitness selection sees)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class EpisodeResult:
    """What one episode says about a BT: ``f_base = (hp_blue - hp_red) + (damage_blue - damage_red)``,
    ``total_reward`` (summed over units and ticks), per-component sums, length in cycles, winner (-1 draw), and
    ``potential``: the change of the state terms' potential over the episode, Phi(last tick) - Phi(first tick),
    where Phi of a tick is its weighted spacing + formation summed over the units it scored (what
    ``total_reward = "potential"`` puts in place of those terms' sums)."""

    f_base: float
    total_reward: float
    components: dict[str, float]
    length: int
    winner: int
    potential: float = 0.0


@dataclass
class Evaluation:
    """The scores of one evaluation (means over its episodes): ``fitness`` (what selection sees), ``f_base``,
    ``total_reward``, reward ``components``, episode ``length`` in cycles, ``wins`` (fraction won by Blue), the
    evaluation ``seed`` (episode k was reset with ``derive_seed(seed, k)``, so it can be replayed exactly), and,
    when ``config.rl.inherit_q``, ``q_table``: the Q-table the last episode ended with, flattened row-major
    (``N_STATES * N_KEYS`` floats, state-major), or a learned gate's weights (``GateConfig.n_weights()`` floats,
    ``gate.mlp`` layout): what a Lamarckian offspring starts from."""

    fitness: float
    f_base: float
    total_reward: float
    components: dict
    length: float
    wins: float
    seed: int = 0
    q_table: tuple[float, ...] | None = None

    def to_dict(self) -> dict:
        """Plain data; ``q_table`` (a list) only when there is one."""
        d = {**self.__dict__, "components": dict(self.components)}
        if self.q_table is None:
            del d["q_table"]
        else:
            d["q_table"] = list(self.q_table)
        return d
