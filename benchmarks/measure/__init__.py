"""Measurement tools, each a ``waiter`` subcommand: ``latency`` (:mod:`.tick_latency`),
``qp-reduction`` (:mod:`.qp_reduction`), ``hard-case`` (:mod:`.hard_case`), ``qpbenchmark``
(:mod:`.qp_testset`)."""
