"""Faults of `pegsn track`: encodings, a BOM, --out onto the input, full-precision times, and a
million rows read fast (the vectorised reader). The tracker itself is tested in tests/tracking."""

from __future__ import annotations

import time

import numpy as np
import pytest

from pegsn.cli import main
from pegsn.errors import PegsnError
from pegsn.tracking.csv_io import read_reports, write_tracks


def test_a_latin_1_file_is_one_line_naming_the_line(tmp_path, capsys):
    (tmp_path / "r.csv").write_bytes("t,x,y\n0,1,2\n1,2,3 caf\xe9\n".encode("latin-1"))
    assert main(["track", str(tmp_path / "r.csv"), "--out", str(tmp_path / "o.csv"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert ":3: not UTF-8 (byte 0xe9)" in err and "\n" not in err
    assert not (tmp_path / "o.csv").exists()


def test_a_byte_order_mark_is_accepted(tmp_path):
    (tmp_path / "r.csv").write_bytes(b"\xef\xbb\xbft,x,y\n0,1,2\n")
    reports = read_reports(tmp_path / "r.csv")
    assert reports.position.tolist() == [[1.0, 2.0]]


@pytest.mark.parametrize("out", ["r.csv", "./r.csv", "", "sub"])
def test_an_out_onto_the_input_empty_or_a_folder_is_refused(tmp_path, monkeypatch, capsys, out):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "r.csv").write_text("t,x,y\n0,1,2\n")
    assert main(["track", "r.csv", "--out", out, "--quiet"]) == 2
    assert capsys.readouterr().err.startswith("pegsn: --out")
    assert (tmp_path / "r.csv").read_text() == "t,x,y\n0,1,2\n"


def test_times_are_written_in_full_precision(tmp_path):
    rows = [[1.7e9 + k, 1, *np.zeros(11)] for k in range(30)]
    write_tracks(rows, tmp_path / "o.csv")
    times = [float(line.split(",")[0]) for line in (tmp_path / "o.csv").read_text().splitlines()[1:]]
    assert times == [1.7e9 + k for k in range(30)]


@pytest.mark.parametrize("text, message", [
    ("t,x,y\n0,1,2\n1,a,3\n", ":3: values must be numbers"),
    ("t,x,y\n0,1,2\n\n1,2\n", ":4: expected 3 values"),
    ("t,x,y\n1,1,2\n0,1,2\n", ":3: rows must come in arrival order"),
    ("t,x,y,t_sensed\n1,1,2,3\n", ":2: t_sensed must be <= t"),
    ("t,x,y\n0,nan,2\n", ":2: values must be finite"),
    ("", "empty file"),
])
def test_a_bad_row_is_named_by_its_line(tmp_path, text, message):
    (tmp_path / "r.csv").write_text(text)
    with pytest.raises(PegsnError, match=message):
        read_reports(tmp_path / "r.csv")


def test_a_million_rows_parse_in_seconds(tmp_path):
    """Not a timed assertion on speed (see benchmarks/), only a bound that the row-by-row reader
    (over 60 s on this machine) cannot meet even unloaded; vectorised it takes about a second."""
    n = 1_000_000
    t = np.arange(n) * 1e-3
    data = np.column_stack([t, t % 100, t % 50])
    np.savetxt(tmp_path / "r.csv", data, delimiter=",", header="t,x,y", comments="", fmt="%.6f")
    start = time.process_time()
    reports = read_reports(tmp_path / "r.csv")
    assert len(reports) == n and reports.t_arrival[-1] == pytest.approx(t[-1])
    assert time.process_time() - start < 30
