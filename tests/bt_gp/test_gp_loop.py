"""The GP loop's fast parts against DEAP's own implementations: ScoredTree's cached codes, height, string and copies;
SUS, elites and the champion over arrays; the seeds of a generation in one call; the run's evaluation timer."""

from __future__ import annotations

import copy
import json
import random
import time

import numpy as np
import pytest
from deap import gp, tools
from hypothesis import given, settings
from hypothesis import strategies as st

import bt_gp
from bt_gp.deap_tools import SHIFT_EPSILON, sus_shifted
from bt_gp.evaluation.seeds import derive_seed, derive_seeds
from bt_gp.primitives import ensure_creator_classes, make_pset
from bt_gp.runs.evolution import _FileWriter, _first_best, _ranked, run
from bt_gp.trees.nodes import CODE_OF, BTSyntaxError, height, parse, to_string

PSET = make_pset()
FITNESS, INDIVIDUAL = ensure_creator_classes()


def grown(seed: int, max_height: int = 7) -> gp.PrimitiveTree:
    random.seed(seed)
    return INDIVIDUAL(gp.genGrow(PSET, 0, max_height))


def assert_matches_deap(tree: gp.PrimitiveTree) -> None:
    """Codes, height and string of a ScoredTree equal what DEAP computes from its nodes alone."""
    plain = gp.PrimitiveTree(list(tree))
    assert str(tree) == gp.PrimitiveTree.__str__(plain)
    assert tree.height == gp.PrimitiveTree.height.fget(plain)
    assert list(tree.codes()) == parse(gp.PrimitiveTree.__str__(plain))


def test_heights_worked_by_hand():
    assert [height(t) for t in ("ACE", "Selector2(CFE, ACE)", "Sequence3(CFE, Selector2(CFA, MTCA), ACE)")] == [0, 1, 2]
    assert height([9, 4, 7, 5, 2]) == 2 and height(bytes([0])) == 0
    assert to_string(bytes([9, 4, 7, 5, 2])) == "Sequence2(CFE, Selector2(CFA, MTCA))"
    with pytest.raises(BTSyntaxError, match=r"node 2 \(Sequence2\) lacks children"):
        height(bytes([7, 0, 9, 4]))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_scored_trees_match_deap(seed):
    assert_matches_deap(grown(seed))


OPERATIONS = ("cx", "mutate", "node", "insert", "shrink", "slice", "list")


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.sampled_from(OPERATIONS), min_size=1, max_size=12))
def test_codes_follow_every_change_of_the_nodes(seed, operations):
    """DEAP's operators and plain list changes, each followed by a check against DEAP: the cached codes and height
    never go stale, on the tree, on the copies it was made from, or on its copies."""
    a, b = grown(seed, 5), grown(seed + 1, 5)
    before = copy.deepcopy(a)
    frozen = str(before), before.height
    for op in operations:
        assert a.height >= 0 and b.height >= 0  # cached, so that every change has a cache to keep or forget
        if op == "cx":
            gp.cxOnePoint(a, b)
        elif op == "mutate":
            gp.mutUniform(a, expr=lambda pset, type_: gp.genFull(pset, 0, 2, type_), pset=PSET)
        elif op == "node":
            gp.mutNodeReplacement(a, PSET)
        elif op == "insert":
            gp.mutInsert(a, PSET)
        elif op == "shrink":
            gp.mutShrink(a)
        elif op == "slice":
            a[a.searchSubtree(random.randrange(len(a)))] = b[b.searchSubtree(random.randrange(len(b)))]
        else:
            every_list_change(a)
        assert_matches_deap(a)
        assert_matches_deap(b)
        a = a.clone() if random.random() < 0.5 else copy.deepcopy(a)
    assert (str(before), before.height) == frozen  # the copy is untouched by changes of the original


def every_list_change(tree: gp.PrimitiveTree) -> None:
    """Each list method that changes the nodes, with the codes cached before it and checked after it (the tree is
    not one tree in between; it is the same tree at the end)."""
    nodes = list(tree)
    changes = (
        lambda: tree.pop(),
        lambda: tree.append(nodes[-1]),
        lambda: tree.insert(0, nodes[0]),
        lambda: tree.__delitem__(0),
        lambda: tree.remove(tree[-1]),
        lambda: tree.extend(nodes[-1:]),
        lambda: tree.__iadd__(nodes[:1]),
        lambda: tree.__imul__(2),
        lambda: tree.reverse(),
        lambda: tree.sort(key=id),
        lambda: tree.clear(),
        lambda: tree.extend(nodes),
    )
    for change in changes:
        tree.codes()
        change()
        assert list(tree.codes()) == [CODE_OF[node.name] for node in tree]


def test_copies_share_the_scores_and_own_their_fitness_and_nodes():
    tree = INDIVIDUAL.from_string("Selector2(Sequence2(CFE, ACE), MTCA)", PSET)
    tree.fitness.values = (2.5,)
    tree.evaluation = {"fitness": 2.5}
    tree.note = ["a user's attribute"]
    for clone in (tree.clone(), copy.deepcopy(tree), bt_gp.toolbox().clone(tree)):
        assert type(clone) is type(tree) and clone == tree and clone is not tree
        assert clone.evaluation is tree.evaluation and clone.fitness.values == (2.5,)
        del clone.fitness.values
        assert tree.fitness.valid and not clone.fitness.valid
        assert clone.note == tree.note and clone.note is not tree.note  # deep-copied, as DEAP would
        clone[0 : len(clone)] = [PSET.mapping["ACE"]]
        assert str(clone) == "ACE" and len(tree) > 1


class _Shifted:
    """What the former selection gave DEAP: an individual whose ``shifted_fitness`` attribute it samples by."""

    def __init__(self, value: float) -> None:
        self.shifted_fitness = FITNESS((value,))


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.one_of(st.floats(-1e6, 1e6), st.sampled_from([-3.0, 0.0, 1.5, 7.25])), min_size=1, max_size=60),
    st.integers(1, 120),
    st.integers(0, 2**32 - 1),
)
def test_sus_picks_what_deap_picks(fits, k, seed):
    """``sus_shifted`` equals ``tools.selStochasticUniversalSampling`` on ``F - min F + 1e-6`` (ties, negative and
    large values included), and leaves ``random`` in the same state."""
    low = min(fits)
    individuals = [_Shifted(f - low + SHIFT_EPSILON) for f in fits]
    random.seed(seed)
    try:
        index = {id(ind): i for i, ind in enumerate(individuals)}
        want = [
            index[id(ind)] for ind in tools.selStochasticUniversalSampling(individuals, k, fit_attr="shifted_fitness")
        ]
    except IndexError:  # DEAP's scan can run past the last individual by rounding: ours stops at the last
        return
    after = random.random()
    random.seed(seed)
    got = sus_shifted(fits, k).tolist()
    assert got == want and random.random() == after


def test_sus_of_individuals_is_the_toolbox_select():
    tb = bt_gp.toolbox()
    random.seed(1)
    pop = tb.population(30)
    for i, ind in enumerate(pop):
        ind.fitness.values = (float((i * 7) % 11) - 5,)
    random.seed(2)
    picked = tb.select(pop, 25)
    random.seed(2)
    index = {id(ind): i for i, ind in enumerate(pop)}
    assert [index[id(p)] for p in picked] == sus_shifted([ind.fitness.values[0] for ind in pop], 25).tolist()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from([-2.0, -0.0, 0.0, 1.0, 3.5, 1e9]), min_size=1, max_size=40), st.integers(1, 40))
def test_elites_and_champion_are_deaps(fits, k):
    pop = []
    for f in fits:
        ind = INDIVIDUAL([PSET.mapping["ACE"]])
        ind.fitness.values = (f,)
        pop.append(ind)
    index = {id(ind): i for i, ind in enumerate(pop)}
    assert [index[id(ind)] for ind in tools.selBest(pop, k)] == _ranked(fits)[:k]
    assert pop[_first_best(fits)] is max(pop, key=lambda ind: ind.fitness.values[0])


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**63 - 1), st.integers(0, 5000), st.lists(st.integers(0, 2**40), max_size=30))
def test_seeds_of_a_generation_in_one_call(run_seed, gen, indices):
    assert derive_seeds((run_seed, gen), indices) == [derive_seed(run_seed, gen, i) for i in indices]
    expected = int(np.random.SeedSequence([run_seed, gen, 7]).generate_state(1, np.uint64)[0] >> np.uint64(1))
    assert derive_seeds((run_seed, gen), [7]) == [expected]


def test_seeds_outside_the_kernel_range_come_from_numpy():
    assert derive_seeds((2**64, 2), [3, 2**70]) == [derive_seed(2**64, 2, 3), derive_seed(2**64, 2, 2**70)]


def test_a_run_times_its_evaluation_calls(tmp_path):
    config = bt_gp.Config(
        population=10, generations=3, elites=1, backend="serial", seed=4, env=bt_gp.EnvConfig(max_cycles=300)
    )
    start = time.perf_counter()
    result = run(config, tmp_path / "r")
    assert 0 < result.evaluation_s < time.perf_counter() - start


def test_background_files_are_written_in_order_and_failures_raised(tmp_path):
    files = _FileWriter()
    for k in range(20):
        files.write(tmp_path / "a.json", json.dumps(k))
    files.write(tmp_path / "missing" / "b.json", "{}")
    with pytest.raises(FileNotFoundError):
        files.close()
    assert json.loads((tmp_path / "a.json").read_text()) == 19


def test_the_checkpoint_never_lags_the_log_by_more_than_a_generation(tmp_path):
    """Checkpoints are written in the background, but the previous generation's is on disk before a generation is
    logged: a run killed at any moment resumes from at most one generation back."""
    config = bt_gp.Config(
        population=8,
        generations=6,
        elites=1,
        backend="serial",
        seed=5,
        checkpoint_every=1,
        env=bt_gp.EnvConfig(max_cycles=300),
    )
    seen = []

    def progress(row, total):
        if row["gen"]:  # (generation 0's may be in hand)
            seen.append((row["gen"], json.loads((tmp_path / "r" / "checkpoint.json").read_text())["generation"]))

    run(config, tmp_path / "r", progress=progress)
    assert len(seen) == 6 and all(logged - checkpointed <= 1 for logged, checkpointed in seen)
