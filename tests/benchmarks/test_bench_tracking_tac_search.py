"""``benchmarks/bench_tracking_tac_search.py``'s command line."""


def test_oracle_and_hybrid_are_refused_together_in_one_line(refusal):
    """``--oracle`` and ``--hybrid`` start the chains differently: both together exit with status 2
    and one error line naming them, before any scene is made (they used to run as ``--oracle``
    alone, silently: fails so)."""
    line = refusal("bench_tracking_tac_search.py", ["0", "1", "--oracle", "--hybrid"])
    assert line.endswith(": argument --hybrid: not allowed with argument --oracle (see --help)")


def test_no_arguments_mean_seed_0_at_the_trackers_own_steps(parse_only, script):
    args = parse_only("bench_tracking_tac_search.py", [])
    samples = script("bench_tracking_tac_search.py")["tac_online"].SAMPLES
    assert (args.seed, args.samples, args.oracle, args.hybrid) == (0, samples, False, False)
