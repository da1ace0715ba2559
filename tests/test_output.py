"""Output folders and files: the refusals, the atomic replace, recovery after kills, the umask."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import textwrap

import pytest

from pegsn import output
from pegsn.errors import PegsnError


def write_folder(out, text="new"):
    with output.staged(out) as folder:
        (folder / "a.txt").write_text(text)


def python(code, cwd):
    """Run ``code`` in a fresh interpreter (so it may be killed); its return code."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, env=env, timeout=60).returncode


def test_a_staged_folder_lists_what_it_holds_and_may_be_replaced(tmp_path):
    out = tmp_path / "deep" / "out"
    write_folder(out, "one")
    assert json.loads((out / output.MARKER).read_text())["files"] == ["a.txt"]
    write_folder(out, "two")
    assert (out / "a.txt").read_text() == "two"
    assert sorted(path.name for path in out.parent.iterdir()) == ["out"]  # nothing staged or aside is left


@pytest.mark.parametrize("name", [".", "..", ""])
def test_the_current_folder_and_its_ancestors_are_refused(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.txt").write_text("precious")
    with pytest.raises(PegsnError, match="^--out"):
        write_folder(name)
    assert sorted(path.name for path in tmp_path.iterdir()) == ["mine.txt"]


def test_a_folder_pegsn_wrote_with_a_user_file_added_is_refused(tmp_path):
    out = tmp_path / "out"
    write_folder(out)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(PegsnError, match="'notes.txt', which pegsn did not write"):
        write_folder(out)
    assert (out / "notes.txt").read_text() == "mine"


def test_a_sub_folder_with_its_own_marker_is_pegsns(tmp_path):
    out = tmp_path / "sweep"
    output.claim(out, files=("results.parquet",))
    write_folder(out / "report")
    assert output.check_folder(out) == out


def _place(tmp_path, kind):
    """A path of ``kind`` under ``tmp_path`` that no output may take."""
    if kind in ("under a file", "a file"):
        (tmp_path / "f").write_text("x")
        return tmp_path / "f" / "sub" if kind == "under a file" else tmp_path / "f"
    if kind == "a symlink":
        (tmp_path / "real").mkdir()
        (tmp_path / "link").symlink_to(tmp_path / "real")
        return tmp_path / "link"
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "x").write_text("x")
    return tmp_path / "mine"


@pytest.mark.parametrize("kind, message", [
    ("under a file", "which is a file"), ("a file", "is a file"), ("a symlink", "symbolic link"),
    ("a foreign folder", "did not write"),
])
def test_files_symlinks_and_foreign_folders_are_refused_and_left_alone(tmp_path, kind, message):
    out = _place(tmp_path, kind)
    before = sorted(str(path) for path in tmp_path.rglob("*"))
    with pytest.raises(PegsnError, match=message):
        write_folder(out)
    assert sorted(str(path) for path in tmp_path.rglob("*")) == before


def test_an_unwritable_place_is_refused_before_the_block_runs():
    ran = []
    with pytest.raises(PegsnError, match="cannot write there"):
        with output.staged("/proc/pegsn-cannot-be-here"):
            ran.append(True)
    assert ran == []


def test_an_exception_between_the_renames_puts_the_old_folder_back(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_folder(out, "old")

    def interrupt():
        raise KeyboardInterrupt

    monkeypatch.setattr(output, "_between_renames", interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_folder(out, "new")
    assert (out / "a.txt").read_text() == "old"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out"]


def test_a_kill_between_the_renames_is_recovered_by_the_next_run(tmp_path, capsys):
    out = tmp_path / "out"
    write_folder(out, "old")
    code = f"""
        import os, signal
        from pegsn import output
        output._between_renames = lambda: os.kill(os.getpid(), signal.SIGKILL)
        with output.staged({str(out)!r}) as folder:
            (folder / "a.txt").write_text("new")
    """
    assert python(code, tmp_path) == -signal.SIGKILL
    left = sorted(path.name for path in tmp_path.iterdir())
    assert not out.exists() and len(left) == 2  # the old folder aside and the new one staged
    assert any(f".{output.ASIDE}-" in name for name in left)
    output.check_folder(out)
    output.recover(out)
    assert (out / "a.txt").read_text() == "old"  # the previous output, intact
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out"]
    assert "restored the previous output" in capsys.readouterr().err
    write_folder(out, "newer")
    assert (out / "a.txt").read_text() == "newer"


def test_a_kill_during_staging_leaves_the_old_folder_and_the_next_run_removes_the_stage(tmp_path, capsys):
    out = tmp_path / "out"
    write_folder(out, "old")
    code = f"""
        import os, signal
        from pegsn import output
        with output.staged({str(out)!r}) as folder:
            (folder / "a.txt").write_text("half")
            os.kill(os.getpid(), signal.SIGKILL)
    """
    assert python(code, tmp_path) == -signal.SIGKILL
    assert (out / "a.txt").read_text() == "old" and len(list(tmp_path.iterdir())) == 2
    write_folder(out, "new")
    assert "removed" in capsys.readouterr().err
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out"]


def test_the_staging_of_a_live_process_is_left_alone(tmp_path):
    out = tmp_path / "out"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".out.{output.STAGE}-{sleeper.pid}-abcd"
        live.mkdir()
        write_folder(out)
        assert live.is_dir()
    finally:
        sleeper.kill()
        sleeper.wait()


def test_folders_and_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_folder(tmp_path / "out")
        with output.staged_file(tmp_path / "t.csv") as scratch:
            scratch.write_text("t\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "out").stat().st_mode) == 0o750
    assert stat.S_IMODE((tmp_path / "t.csv").stat().st_mode) == 0o640


def test_a_file_equal_to_an_input_or_a_folder_holding_one_is_refused(tmp_path):
    source = tmp_path / "in.csv"
    source.write_text("t,x,y\n")
    with pytest.raises(PegsnError, match="the input"):
        output.check_file(tmp_path / "." / "in.csv", inputs=[source])
    with pytest.raises(PegsnError, match="the input"):
        output.check_folder(tmp_path, inputs=[source])
    with pytest.raises(PegsnError, match="is a folder"):
        output.check_file(tmp_path)


def test_a_failing_block_leaves_neither_its_stage_nor_the_parents_it_made(tmp_path):
    with pytest.raises(ValueError):
        with output.staged(tmp_path / "a" / "b" / "out") as folder:
            (folder / "x").write_text("half")
            raise ValueError
    assert list(tmp_path.iterdir()) == []
