"""``benchmarks/bench_tracking_tac_scene.py``: its command line and its settings (each test fails
against a mutant: the script on argparse's own parser instead of ``_args.parser``, which prints a
usage line too; a setting that changes a second value)."""

from dataclasses import asdict, fields

import pytest

NAME = "bench_tracking_tac_scene.py"


@pytest.mark.parametrize("argv, message", [
    (["--only", "ours,r_std=3"], "argument --only: 'r_std=3': allowed are ours, r_std=0.25,"),
    (["-1"], "argument SEED: must be a whole number of at least 0, not '-1'"),
    (["0", "--samples", "0"], "argument --samples: must be a whole number of at least 1, not '0'"),
    (["--samples", "many"], "argument --samples: must be a whole number of at least 1, not 'many'"),
])
def test_usage_mistakes_are_one_line_and_exit_2_before_any_scene(refusal, argv, message):
    assert message in refusal(NAME, argv)


def test_each_setting_changes_one_value_of_ours_but_the_matlab_demos(script):
    """The sensitivity settings vary one dynamics value at a time; the demo's scene is the one
    stated in the module docstring (a fixed speed of 3 m/s within [1, 5], q = r = 0.3, p_z 0.01)."""
    bench = script(NAME)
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
