"""Behaviour trees as arrays of node codes: the paper's node set, parsing and printing a tree's
text, its height, and the compiled tree the evaluators tick (:mod:`.nodes`). The DEAP primitive set over these
nodes is :mod:`bt_gp.primitives` (``make_pset()``)."""
