"""`pegsn run`: output folder, JSON, determinism, and one-line errors with exit status 2."""

import json
import subprocess
import sys

import pytest

from pegsn.cli import main
from pegsn.sim.result import CLOCKS

FAST = ["--set", "evaders.count=2", "--set", "pursuers.count=2", "--set", "sim.duration_s=30", "--quiet"]


def test_run_writes_summary_config_and_picture(tmp_path, capsys):
    out = tmp_path / "game"
    assert main(["run", *FAST, "--seed", "3", "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    for key in ("captured", "evaders", "time_to_capture_all", "capture_times", "energy_used",
                "min_separation", "collisions", "tracking_gospa_mean", "wall_time_s", "kernel_load_s"):
        assert key in printed
    assert json.loads((out / "summary.json").read_text()) == printed
    assert "seed = 3" in (out / "config.toml").read_text()
    assert (out / "game.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "replay.html").exists() and "game.png" in (out / "report.md").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["game"]


def test_no_plot_draws_nothing_and_imports_no_matplotlib(tmp_path):
    """In a fresh interpreter (this one may have imported matplotlib already)."""
    code = ("import sys; from pegsn.cli import main; "
            f"main(['run', *{FAST!r}, '--no-plot', '--json', '--out', {str(tmp_path / 'game')!r}]); "
            "sys.exit(10 if 'matplotlib' in sys.modules else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["evaders"] == 2
    files = sorted(p.name for p in (tmp_path / "game").iterdir() if not p.name.startswith("."))
    assert files == ["config.toml", "replay.html", "report.md", "summary.json"]


def test_an_animation_path_with_a_folder_is_written_there_and_listed(tmp_path, capsys):
    short = [arg.replace("sim.duration_s=30", "sim.duration_s=4") for arg in FAST]
    movie = tmp_path / "movies" / "a.gif"
    assert main(["run", *short, "--out", str(tmp_path / "game"), "--animate", str(movie)]) == 0
    assert movie.read_bytes()[:3] == b"GIF" and sorted(p.name for p in movie.parent.iterdir()) == ["a.gif"]
    closing = capsys.readouterr().err
    assert str(movie) in closing and "replay.html" in closing
    assert not list((tmp_path / "game").glob("*.gif"))


def test_same_seed_same_json(tmp_path, capsys):
    outputs = []
    for name in ("a", "b"):
        main(["run", *FAST, "--seed", "8", "--out", str(tmp_path / name), "--json"])
        summary = json.loads(capsys.readouterr().out)
        outputs.append({key: value for key, value in summary.items() if key not in CLOCKS})
    assert outputs[0] == outputs[1]


def _exit_code(argv):
    """``main``'s exit status, whether it returns it or argparse raises it."""
    try:
        return main(argv)
    except SystemExit as exit_:
        return exit_.code


@pytest.mark.parametrize("argv, field", [
    (["--set", "network.p_d=1.5"], "network.p_d"),
    (["--set", "network.r_t=3"], "network.r_t"),
    (["--set", "tracking.mehod=gnn"], "tracking.mehod"),
    (["missing.toml"], "missing.toml"),
    (["--seed", "x"], "--seed"),
    (["--animate", "movie.avi"], "--animate"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, argv, field):
    out = tmp_path / "never"
    assert _exit_code(["run", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and "\n" not in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_an_existing_foreign_folder_or_file_is_never_replaced(tmp_path, capsys):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    assert _exit_code(["run", *FAST, "--out", str(foreign)]) == 2
    assert _exit_code(["run", *FAST, "--out", str(foreign / "thesis.tex")]) == 2
    assert (foreign / "thesis.tex").read_text() == "precious"
    assert "did not write" in capsys.readouterr().err
    ours = tmp_path / "ours"
    assert _exit_code(["run", *FAST, "--out", str(ours)]) == 0
    assert _exit_code(["run", *FAST, "--out", str(ours)]) == 0  # a folder pegsn wrote may be replaced


def test_version_and_a_users_top_level_help(capsys):
    import pegsn

    assert _exit_code(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"pegsn {pegsn.__version__}"
    assert _exit_code(["--help"]) == 0
    text = capsys.readouterr().out
    assert "examples:" in text and "pegsn config" in text and "exit 2" not in text  # not the module docstring


def test_every_shipped_example_loads(capsys):
    from pathlib import Path

    from pegsn import config
    from pegsn.experiments.sweep import load_sweep

    assert main(["examples"]) == 0
    paths = [Path(line) for line in capsys.readouterr().out.split()]
    assert {p.parent.name for p in paths} == {"scenarios", "sweeps"} and len(paths) >= 6
    for path in paths:
        (config.load if path.parent.name == "scenarios" else load_sweep)(path)


def test_the_first_run_says_the_kernels_are_compiling_once(monkeypatch, capsys):
    from pegsn import progress

    monkeypatch.setattr(progress, "kernels_compiled", lambda: False)
    progress.announce_compilation()
    assert "compiling the numerical kernels" in capsys.readouterr().err
    monkeypatch.setattr(progress, "kernels_compiled", lambda: True)
    progress.announce_compilation()
    assert capsys.readouterr().err == ""
    monkeypatch.undo()
    assert progress.kernels_compiled()  # this checkout has played games: numba's cache is there
