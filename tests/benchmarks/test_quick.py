"""``benchmarks/quick.py``, what ``make bench`` runs: every benchmark once, with the arguments it lists or
none, each in its own process, a failure not stopping the others.

The first test fails if a benchmark needs an argument that ``QUICK`` does not give it (as
``bench_game_trackers.py`` did when ``make bench`` ran every script bare), or if an entry of ``QUICK``
is one its script refuses."""

from pathlib import Path

import pytest

BENCHES = sorted(path.name for path in (Path(__file__).parents[2] / "benchmarks").glob("bench_*.py"))


@pytest.mark.parametrize("name", BENCHES)
def test_every_benchmark_takes_what_make_bench_gives_it(parse_only, script, name):
    quick = script("quick.py")
    assert quick["benchmarks"]() == BENCHES
    parse_only(name, quick["QUICK"].get(name, []))


def test_its_table_names_only_benchmarks_that_exist(script):
    assert set(script("quick.py")["QUICK"]) <= set(BENCHES)


def test_a_failing_benchmark_does_not_stop_the_others(script, tmp_path, capfd):
    """Three stand-in benchmarks: the second fails, the third gets its arguments from ``QUICK``; the
    exit status is 1 and the failure is named."""
    (tmp_path / "bench_a.py").write_text("print('{\"a\": 1}')\n")
    (tmp_path / "bench_b.py").write_text("raise SystemExit(3)\n")
    (tmp_path / "bench_c.py").write_text("import sys; print(sys.argv[1:])\n")
    main = script("quick.py")["main"]
    main.__globals__.update(HERE=tmp_path, QUICK={"bench_c.py": ["--size", "1"]})
    assert main([]) == 1
    out, err = capfd.readouterr()
    assert out == "{\"a\": 1}\n['--size', '1']\n"
    assert [line.split(":")[0] for line in err.splitlines()] == [
        "== bench_a.py", "== bench_a.py", "== bench_b.py", "== bench_b.py", "== bench_c.py --size 1", "== bench_c.py",
        "quick.py"]
    assert ", exit status 3" in err.splitlines()[3] and err.splitlines()[-1].endswith("failed: bench_b.py")
    assert main(["c"]) == 0 and capfd.readouterr().out == "['--size', '1']\n"
