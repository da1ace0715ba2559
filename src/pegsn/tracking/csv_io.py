"""The CSV files of ``pegsn track``: reports in (``t,x,y[,t_sensed]``), tracks out.

The reader is vectorised (pyarrow's CSV reader, then numpy checks), so a million rows parse in
about a second with memory proportional to the file; only when it refuses a file does a
row-by-row pass run, to name the first bad line. UTF-8 with or without a byte-order mark;
any other encoding is one line naming the line of the first bad byte. The writer writes every
number, times included, in full precision (``repr``), through :func:`pegsn.output.staged_file`.
"""

from __future__ import annotations

import codecs
import csv
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv

from pegsn import output
from pegsn.errors import PegsnError
from pegsn.network.base import Reports

COLUMNS = ["t", "track_id", "x", "y", "vx", "vy", "P_xx", "P_xy", "P_yy", "P_vxvx", "P_vyvy", "P_xvx", "P_yvy"]


def read_reports(path: Path) -> Reports:
    """Reports from a CSV file; a bad row raises PegsnError naming its line number."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise PegsnError(f"{path}: cannot read the reports ({error.strerror})") from None
    raw = raw.removeprefix(codecs.BOM_UTF8)
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        raise PegsnError(f"{path}:{line}: not UTF-8 (byte 0x{raw[error.start]:02x}); save the file as UTF-8") from None
    try:
        table = pacsv.read_csv(pa.py_buffer(raw), parse_options=pacsv.ParseOptions(ignore_empty_lines=True),
                               convert_options=pacsv.ConvertOptions(column_types={
                                   name: pa.float64() for name in ("t", "x", "y", "t_sensed")}))
        header = [name.strip() for name in table.column_names]
        if not {"t", "x", "y"} <= set(header) or not set(header) <= {"t", "x", "y", "t_sensed"}:
            raise ValueError
        columns = {name.strip(): table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
        t, x, y = (np.asarray(columns[name], dtype=float) for name in ("t", "x", "y"))
        t_sensed = np.asarray(columns.get("t_sensed", t), dtype=float)
        finite = np.isfinite(t).all() and np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(t_sensed).all()
        if not finite or (t_sensed > t + 1e-9).any() or (np.diff(t) < -1e-9).any():
            raise ValueError
    except (pa.ArrowInvalid, ValueError, KeyError):
        _check_rows(path, raw.decode("utf-8"))
        raise
    return Reports(position=np.column_stack([x, y]), t_sensed=t_sensed, t_arrival=t)


def _check_rows(path: Path, text: str) -> None:
    """The row-by-row check, run only once the fast reader has refused a file: it names the bad line."""
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise PegsnError(f"{path}: empty file; expected a header t,x,y[,t_sensed]")
    header = [h.strip() for h in rows[0]]
    if not {"t", "x", "y"} <= set(header) or not set(header) <= {"t", "x", "y", "t_sensed"}:
        raise PegsnError(f"{path}:1: header must name t,x,y and optionally t_sensed, got {','.join(header)}")
    col = {name: header.index(name) for name in header}
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise PegsnError(f"{path}:{line}: expected {len(header)} values, got {len(row)}")
        try:
            t, x, y = (float(row[col[k]]) for k in ("t", "x", "y"))
            t_sensed = float(row[col["t_sensed"]]) if "t_sensed" in col else t
        except ValueError:
            raise PegsnError(f"{path}:{line}: values must be numbers, got {','.join(row)}") from None
        if not all(math.isfinite(v) for v in (t, x, y, t_sensed)):
            raise PegsnError(f"{path}:{line}: values must be finite numbers")
        if t_sensed > t + 1e-9:
            raise PegsnError(f"{path}:{line}: t_sensed must be <= t (sensed before it arrived)")
        if values and t < values[-1][0] - 1e-9:
            raise PegsnError(f"{path}:{line}: rows must come in arrival order (t not decreasing)")
        values.append((t, x, y, t_sensed))
    raise PegsnError(f"{path}: not a CSV of reports t,x,y[,t_sensed]")



def write_tracks(rows: list[list[float]], out: Path, inputs: tuple[Path, ...] = ()) -> None:
    """Write the rows to ``out`` through a temporary file, so nothing is half-written; every number in full."""
    try:
        with output.staged_file(out, inputs=inputs) as scratch, scratch.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(COLUMNS)
            writer.writerows([repr(float(r[0])), int(r[1]), *(repr(float(v)) for v in r[2:])] for r in rows)
    except OSError as error:
        raise PegsnError(f"--out {out}: cannot write the tracks ({error.strerror})") from None
