"""``benchmarks/bench_tracking_tac_scene.py``: its command line and its settings (each test fails
against a mutant: the script on argparse's own parser instead of ``_args.parser``, which prints a usage line too; a setting
that changes a second value)."""

import runpy
from dataclasses import asdict, fields
from pathlib import Path

import pytest

BENCH = Path(__file__).parents[2] / "benchmarks" / "bench_tracking_tac_scene.py"


@pytest.fixture
def bench(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH.parent))  # it imports _args and bench_tracking_tac_errors, as a script does
    return runpy.run_path(str(BENCH))


@pytest.mark.parametrize("argv, message", [
    (["--only", "ours,r_std=3"], "argument --only: 'r_std=3': allowed are ours, r_std=0.25,"),
    (["-1"], "argument SEED: must be a whole number of at least 0, not '-1'"),
    (["0", "--samples", "0"], "argument --samples: must be a whole number of at least 1, not '0'"),
    (["--samples", "many"], "argument --samples: must be a whole number of at least 1, not 'many'"),
])
def test_usage_mistakes_are_one_line_and_exit_2_before_any_scene(bench, capsys, argv, message):
    with pytest.raises(SystemExit) as exit_:
        bench["main"](argv)
    assert exit_.value.code == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and message in err


def test_each_setting_changes_one_value_of_ours_but_the_matlab_demos(bench):
    """The sensitivity settings vary one dynamics value at a time; the demo's scene is the one
    stated in the module docstring (a fixed speed of 3 m/s within [1, 5], q = r = 0.3, p_z 0.01)."""
    ours = asdict(bench["OURS"])
    assert bench["SETTINGS"]["ours"] == bench["OURS"]
    for name, dynamics in bench["SETTINGS"].items():
        changed = {f.name for f in fields(dynamics) if getattr(dynamics, f.name) != ours[f.name]}
        if name == "matlab_demo":
            assert changed == {"p_z", "q_std", "r_std", "speed", "speed_range"}
            assert (dynamics.speed, dynamics.speed_range, dynamics.q_std, dynamics.r_std, dynamics.p_z) == \
                (3.0, (1.0, 5.0), 0.3, 0.3, 0.01)
        elif name != "ours":
            field, value = name.split("=")
            assert changed == {field} and getattr(dynamics, field) == float(value)
