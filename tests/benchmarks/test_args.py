"""``benchmarks/_args.py``: every benchmark refuses a usage mistake in one line naming the argument and
what it allows, with exit status 2 and no traceback, before it measures anything.

Each test fails against a mutant: a script on argparse's own parser (a usage line, then the error),
one that reads ``sys.argv`` by hand (a traceback), or one whose type or check is gone (it runs)."""

import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).parents[2] / "benchmarks"
SCRIPTS = sorted(path.name for path in BENCHMARKS.glob("*.py") if not path.name.startswith("_"))


@pytest.mark.parametrize("name", SCRIPTS)
def test_every_script_refuses_an_argument_it_does_not_take(script, refusal, name):
    """After arguments it takes (``make bench``'s, ``benchmarks/quick.py``), so that what it refuses is the stray one."""
    argv = script("quick.py")["QUICK"].get(name, []) + ["--no-such-option"]
    assert refusal(name, argv).endswith(": unrecognized arguments: --no-such-option (see --help)")


@pytest.mark.parametrize("name, argv, message", [
    ("bench_game_trackers.py", ["harsh", "1"], "argument seeds: must be a whole number of at least 2, not '1'"),
    ("bench_game_trackers.py", ["hard"], "argument case: invalid choice: 'hard' (choose from 'harsh', 'default')"),
    ("bench_avoidance_paired.py", [], "the following arguments are required: {rows,pair}"),
    ("bench_avoidance_paired.py", ["rows", "swap", "many"], "argument seeds: must be a whole number of at least 1"),
    ("bench_avoidance_paired.py", ["pair", "no-such.json", "new.json"], "argument OLD.json: cannot read no-such.json"),
    ("bench_tracking_online_loss.py", ["3", "-1"], "argument DELAY: must be a finite number of at least 0 and at most 40"),
    ("bench_tracking_online_loss.py", ["3", "inf"], "argument DELAY: must be a finite number of at least 0 and at most 40 "
                                                    "(the scene's length in scans: past it most reports arrive after "
                                                    "the scene ends), not 'inf'"),
    ("bench_tracking_online_loss.py", ["3", "1e308"], "argument DELAY: must be a finite number of at least 0 and at"),
    ("bench_tracking_delay.py", ["1"], "argument SEEDS: must be a whole number of at least 2 (a paired interval needs "
     "two seeds), not '1'"),  # its intervals were NaN, which strict JSON refuses
    ("bench_tracking_delay.py", ["2", "inf"], "argument DELAY: must be a finite number of at least 0 and at most 40"),
    ("bench_tracking_delay.py", ["2", "0", "40.5"], "argument DELAY: must be a finite number of at least 0 and at most"),
    ("bench_tracking_vc_search.py", ["2", "inf"], "argument FALSE_ALARMS: must be a finite number of at least 0 and at"),
    ("bench_tracking_vc_search.py", ["2", "10", "1e308"], "argument FALSE_ALARMS: must be a finite number of at least 0 "
     "and at most 1000 (10,000 false reports a window: the neighbourhood tables take time in the square of the reports)"),
    ("bench_follower_game.py", ["--seconds", "inf"], "argument --seconds: must be a finite number of at least 0.1 and"),
    ("bench_tracking_delay.py", ["2", "--only", "gnn"], "argument --only: 'gnn': allowed are mcmcda_offline,"),
    ("bench_tracking_delay.py", ["2", "--set", "samples"], "argument --set: expected tracking.KEY=NUMBER, not 'samples'"),
    ("bench_tracking_delay.py", ["2", "--set", "tracking.sample=9"], "argument --set: tracking.sample: unknown key"),
    ("bench_tracking_online_loss.py", ["1", "--set", "tracking.p_d=2"], "argument --set: tracking.p_d: unknown key"),
    ("bench_tracking_online_loss.py", ["1", "--set", "tracking.window=1"], "argument --set: tracking.window: Input should"),
    ("bench_tracking.py", ["1"], "argument RUNS: must be a whole number of at least 2, not '1'"),
    ("bench_tracking_vc_search.py", ["2"], "the following arguments are required: FALSE_ALARMS"),
    ("bench_tracking_tac_errors.py", ["0", "--samples", "0"], "argument --samples: must be a whole number of at least 1"),
    ("bench_envs.py", ["5"], "argument STEPS: must be a whole number of at least 10, not '5'"),
    ("bench_hierarchical.py", ["--seconds", "nan"], "argument --seconds: must be a finite number of at least 0.1 and at"),
    ("bench_hierarchical.py", ["--seconds", "inf"], "argument --seconds: must be a finite number of at least 0.1 and"),
    ("bench_hierarchical.py", ["--seconds", "1e308"], "argument --seconds: must be a finite number of at least 0.1 and "
     "at most 1e+06 (sim.duration_s's bound), not '1e308'"),
    ("bench_follower_game.py", ["--seconds", "2e6"], "argument --seconds: must be a finite number of at least 0.1 and "
     "at most 1e+06 (sim.duration_s's bound), not '2e6'"),
    ("bench_orca_safety.py", ["--scenarios", "swap,game"], "argument --scenarios: 'game': allowed are swap, cross3, ring"),
    ("bench_scale.py", ["--versus", "no-such-revision"], "argument --versus: 'no-such-revision' is not a commit"),
    ("bench_scale.py", ["--set", "network.p_d=2"], "argument --set: network.p_d: "),
    ("bench_scale.py", ["--sizes", "5", "--seeds", "1", "--safety-sizes", "--out", "no-such-folder/scale.json"],
     "argument --out: 'no-such-folder/scale.json': the folder 'no-such-folder' does not exist"),
    ("bench_scale.py", ["--sizes", "5", "--seeds", "1", "--safety-sizes", "--out", "."],
     "argument --out: '.' is a folder; name a file"),
    ("bench_scale.py", ["--sizes", "5", "--seeds", "1", "--safety-sizes", "--out", "scale/"],
     "argument --out: 'scale/' is a folder; name a file"),  # written as the file 'scale' before
    ("replay_close_pair.py", ["--n", "1"], "argument --n: must be a whole number of at least 2, not '1'"),
    ("soak_worker_death.py", ["--runs", "0"], "argument --runs: must be a whole number of at least 1, not '0'"),
    ("quick.py", ["scale,nowhere"], "argument NAME: 'nowhere': allowed are assignment, avoidance_paired,"),
])
def test_a_bad_value_is_refused_naming_its_argument(refusal, name, argv, message):
    assert message in refusal(name, argv)


def test_tracking_settings_are_kept_only_once_the_configuration_takes_them(script, capsys):
    """``bench_tracking_delay.set_tracking`` (its ``--set``, and ``bench_tracking_online_loss.py``'s): a refused
    setting leaves the scene's tracking keys as they were, for the next run in the same process."""
    delay = script("bench_tracking_delay.py")
    command, before = delay["parser"]("", "bench_tracking_delay.py"), dict(delay["TRACKING"])
    with pytest.raises(SystemExit):
        delay["set_tracking"](command, [("window", 1)])
    assert delay["TRACKING"] == before
    delay["set_tracking"](command, [("window", 12), ("accel_noise_std", 0.15)])
    assert delay["TRACKING"] == {**before, "window": 12, "accel_noise_std": 0.15}
    assert delay["config"]().tracking.window == 12


@pytest.fixture
def clone(tmp_path, monkeypatch, script):
    """``benchmarks/_args.py`` looking at a git repository of one commit on the branch ``trunk``, no ``main``:
    ``clone(*REFS)`` makes each ref (e.g. ``refs/remotes/origin/main``) name that commit too."""
    git = lambda *argv: subprocess.run(["git", "-C", str(tmp_path), *argv], check=True, capture_output=True)  # noqa: E731
    git("init", "-q", "-b", "trunk")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "--allow-empty", "-m", "one")
    script("quick.py")  # puts benchmarks/ on sys.path
    monkeypatch.setattr(importlib.import_module("_args"), "ROOT", tmp_path)

    def refs(*names: str) -> str:
        for name in names:
            git("update-ref", name, "HEAD")
        return subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "HEAD"], check=True, capture_output=True,
                              text=True).stdout.strip()
    return refs


def test_an_out_file_in_a_folder_that_cannot_be_written_is_refused(refusal, monkeypatch, tmp_path):
    """``--out`` in a folder the user may not write is refused before the run (it crashed at the end). The
    OS's answer is simulated, as root (CI's containers) may write any folder; without the check the run
    goes on: fails so."""
    access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode: access(path, mode) and Path(path) != tmp_path)
    assert refusal("bench_scale.py", ["--sizes", "5", "--seeds", "1", "--safety-sizes", "--out", f"{tmp_path}/s.json"]
                   ).endswith(f"argument --out: '{tmp_path}/s.json': the folder '{tmp_path}' is not writable (see --help)")


def test_the_follower_baseline_is_not_resolved_while_parsing(clone, parse_only):
    """``bench_follower_game.py`` in a clone without a local ``main``: a bare command line parses (argparse
    type-converted the old default, ``main``, on every parse, and refused what the user never wrote)."""
    clone()
    assert parse_only("bench_follower_game.py", ["--n", "5"]).baseline is None


def test_the_follower_baseline_defaults_to_main_else_origin_main(clone, refusal, script):
    """Without ``--baseline`` the run compares with ``main``, else ``origin/main``; with neither it asks for one."""
    clone()
    assert refusal("bench_follower_game.py", []).endswith(
        "argument --baseline: this clone has neither main nor origin/main: name the revision to compare with "
        "(--baseline REVISION) (see --help)")
    game = script("bench_follower_game.py")
    command = game["parser"]("", "bench_follower_game.py")
    first = clone("refs/remotes/origin/main")
    assert game["default_baseline"](command) == first
    subprocess.run(["git", "-C", str(importlib.import_module("_args").ROOT), "-c", "user.name=t", "-c", "user.email=t@t",
                    "commit", "-q", "--allow-empty", "-m", "two"], check=True)
    assert game["default_baseline"](command) == first  # origin/main, not the newer trunk
    second = clone("refs/heads/main")
    assert second != first and game["default_baseline"](command) == second


@pytest.mark.parametrize("name, option, path, rest", [
    ("bench_follower_game.py", "--baseline", "src/pegsn/following/mpc.py", ["--n", "1", "--seconds", "0.1"]),
    ("bench_scale.py", "--bookkeeping", "src/pegsn/sim/game.py", ["--sizes", "5"])])
def test_a_baseline_revision_without_the_module_is_refused_before_the_run(clone, refusal, name, option, path, rest):
    """A revision that has not the module the benchmark loads from it (the clone's one empty commit) is
    refused in one line before anything runs (the follower's was a ``CalledProcessError`` traceback from
    ``git show`` after its game: fails so without the check)."""
    head = clone("refs/heads/main")
    message = f"argument {option}: the commit {head[:12]} has no {path}: name a revision that holds it (see --help)"
    assert refusal(name, [option, "main", *rest]).endswith(message)


def test_the_default_follower_baseline_without_the_module_is_refused(clone, refusal):
    """The default baseline (``main``) is checked as a given one."""
    head = clone("refs/heads/main")
    assert refusal("bench_follower_game.py", ["--n", "1", "--seconds", "0.1"]).endswith(
        f"argument --baseline: the commit {head[:12]} has no src/pegsn/following/mpc.py: name a revision that holds "
        "it (see --help)")


@pytest.mark.parametrize("name, option", [("bench_scale.py", "--versus"), ("bench_scale.py", "--bookkeeping"),
                                          ("bench_neighbours.py", "--versus"), ("bench_follower_game.py", "--baseline")])
def test_a_revision_is_kept_as_the_commit_it_names(clone, parse_only, name, option):
    """The JSON records the commit a revision named when it ran (its hash), not the name (``main``, ``HEAD``),
    which moves."""
    head = clone("refs/heads/main")
    assert getattr(parse_only(name, [option, "main"]), option[2:]) == head
    assert getattr(parse_only(name, [option, "HEAD~0"]), option[2:]) == head


def test_a_missing_optional_package_is_named_in_one_line(refusal, monkeypatch):
    """``bench_orca_safety.py`` without pyrvo (the bench extra) says so instead of an ImportError."""
    monkeypatch.setitem(sys.modules, "pyrvo", None)  # not installed, as find_spec sees it
    assert refusal("bench_orca_safety.py", ["--seeds", "1"]).endswith(
        ": needs ORCA, the RVO2 library (pyrvo, in the bench extra: pip install -e '.[bench]')")


def test_a_script_run_as_a_script_refuses_in_one_line_without_a_traceback():
    """As ``make bench`` and the README run them: a fresh process, the script's folder on ``sys.path``."""
    env = {**os.environ, "PYTHONPATH": str(BENCHMARKS.parent / "src")}
    done = subprocess.run([sys.executable, str(BENCHMARKS / "bench_game_trackers.py"), "harsh", "forty"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == ("bench_game_trackers.py: argument seeds: must be a whole number of at least 2, "
                           "not 'forty' (see --help)\n")
