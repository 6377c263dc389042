"""Evolve behaviour trees with a plain DEAP loop: ``python -m experiments.deap_example [generations] [population]``.

Everything comes from ``bt_gp.toolbox(config)``; the loop is DEAP's own ``algorithms.eaSimple`` with a Statistics
object and a Hall of Fame, as in DEAP's ``examples/gp/symbreg.py``. Copy it to start your own study.
"""

import random
import sys

import numpy
from deap import algorithms, tools

import bt_gp
from bt_gp.trees.nodes import to_text


def main(generations: int = 5, population: int = 30, seed: int = 1):
    random.seed(seed)
    config = bt_gp.Config(population=population, lam=0.3, elites=1)  # GP+RL fitness, paper's gate settings
    toolbox = bt_gp.toolbox(config)

    pop = toolbox.population(n=population)
    hof = tools.HallOfFame(1)
    stats = tools.Statistics(lambda ind: ind.fitness.values[0])
    stats.register("avg", numpy.mean)
    stats.register("std", numpy.std)
    stats.register("max", numpy.max)

    pop, log = algorithms.eaSimple(
        pop, toolbox, cxpb=0.6, mutpb=0.4, ngen=generations, stats=stats, halloffame=hof, verbose=True
    )
    best = hof[0]
    print(
        f"best F = {best.fitness.values[0]:.2f}  (F_base {best.evaluation['f_base']:.1f}, "
        f"totalReward {best.evaluation['total_reward']:.2f}) on its training episode"
    )
    # the training score is one noisy episode, and the best of many: score the tree on fresh episodes
    held = bt_gp.heldout_evaluations(str(best), config, run_seed=seed, episodes=30)
    print(
        f"held-out over {len(held)} fresh episodes: F_base {numpy.mean([e.f_base for e in held]):.2f}, "
        f"F {numpy.mean([e.fitness for e in held]):.2f}, win rate {numpy.mean([e.wins for e in held]):.2f}"
    )
    print(to_text(str(best)))
    return pop, log, hof


if __name__ == "__main__":
    main(*map(int, sys.argv[1:3]))
