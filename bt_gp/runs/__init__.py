"""Evolution runs: the paper's loop with its log and checkpoints (:mod:`.evolution`), coevolution of Blue's and
Red's trees with the same logs (:mod:`.coevolution`), the backends
that evaluate a generation (:mod:`.backends`: serial, a process pool, Ray), the run directory's files
(:mod:`.rundir`) and the one-writer lock on a folder (:mod:`.dirlock`)."""
