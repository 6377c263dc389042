"""Playing a tree's episodes and scoring them: the env-API reference path (:mod:`.shim`, a
:class:`~bt_gp.evaluation.shim.BTController` driving the PettingZoo env), the fast fused path (:mod:`.fused`, the
same rules in one compiled episode loop), the fitness both feed (:mod:`.fitness`), two trees against each other
on the two-team env for coevolution (:mod:`.pair` on both paths, scored by :mod:`.pair_fitness`), their result
records (:mod:`.results`) and the episode seeds (:mod:`.seeds`)."""
