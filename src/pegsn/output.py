"""Where every command writes: ``--out`` checked before any work, and replaced atomically.

One set of rules serves ``run``, ``figure``, ``avoidance``, ``report`` (:func:`staged`: a whole
folder written aside and renamed in), ``sweep`` (:func:`claim`: a folder filled as games finish)
and ``track`` (:func:`staged_file`: one file). Refused in one line, before anything runs:

* an empty name, ``.``, the current folder or any folder above it;
* a symbolic link (name the folder itself), a path inside a file, an existing file as a folder;
* a folder holding anything pegsn did not write: pegsn's folders carry :data:`MARKER`, which
  lists the files they hold; a sub-folder with its own marker (a sweep's ``report/``) is pegsn's;
* a folder that holds one of the command's inputs; a file that is one of them;
* a place where the user cannot create files (checked by creating the staging folder).

A replace is: the old folder renamed aside, the new one renamed in, then the old one removed.
A run killed in between leaves ``.NAME.pegsn-old-PID-*`` and no ``NAME``; the next run with that
``--out`` renames it back (the previous output, intact) and says so. Staging folders of killed
runs (``.NAME.pegsn-stage-PID-*``, the process gone) are removed and reported the same way.
Folders and files are created with the user's umask.
"""

from __future__ import annotations

import glob
import json
import os
import secrets
import shutil
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from pegsn.errors import PegsnError

#: Written into every output folder: the names pegsn wrote there, so a later run may replace that
#: folder and no other.
MARKER = ".pegsn-output"
STAGE, ASIDE = "pegsn-stage", "pegsn-old"


def _between_renames() -> None:
    """Called between the two renames of a replace: a seam for the fault-injection tests."""


def check_folder(out: str | Path, *, inputs: Iterable[Path] = (), flag: str = "--out") -> Path:
    """Refuse an output folder by the rules of this module; returns it as a :class:`Path`."""
    out = _checked_path(out, inputs, flag)
    if out.exists() and not out.is_dir():
        raise PegsnError(f"{flag} {out}: is a file; name a new folder or one pegsn wrote")
    foreign = _foreign(out) if out.is_dir() else None
    if foreign is not None:
        raise PegsnError(f"{flag} {out}: holds {foreign!r}, which pegsn did not write; "
                         "name a new or empty folder")
    return out


def check_file(out: str | Path, *, inputs: Iterable[Path] = (), flag: str = "--out") -> Path:
    """Refuse an output file by the rules of this module; returns it as a :class:`Path`."""
    out = _checked_path(out, inputs, flag)
    if out.is_dir():
        raise PegsnError(f"{flag} {out}: is a folder; name a file")
    return out


@contextmanager
def staged(out: str | Path, *, inputs: Iterable[Path] = (), flag: str = "--out") -> Iterator[Path]:
    """Check ``out``, then yield a fresh staging folder beside it that replaces it if the block succeeds.

    The staging folder is made before the block runs, so an unwritable place is refused before any
    work. If the block raises (an error, Ctrl-C, SIGTERM), the staging folder is removed and ``out``
    is left as it was.
    """
    out = check_folder(out, inputs=inputs, flag=flag)
    recover(out)
    with _scratch(out, flag, lambda path: os.mkdir(path)) as stage:
        yield stage
        names = sorted(path.name for path in stage.iterdir())
        (stage / MARKER).write_text(json.dumps({"written_by": "pegsn", "files": names}) + "\n")
        _replace(stage, out)


@contextmanager
def staged_file(out: str | Path, *, inputs: Iterable[Path] = (), flag: str = "--out") -> Iterator[Path]:
    """Check ``out``, then yield a temporary file name beside it that replaces it if the block succeeds."""
    out = check_file(out, inputs=inputs, flag=flag)
    recover(out)
    with _scratch(out, flag, lambda path: path.open("x").close()) as scratch:
        yield scratch
        os.replace(scratch, out)


def claim(out: str | Path, files: Iterable[str], *, inputs: Iterable[Path] = (), flag: str = "--out") -> Path:
    """Check ``out`` and make it pegsn's (created with its marker) for a command that fills it in place.

    ``files``: the names the command writes there (the marker lists them).
    """
    out = check_folder(out, inputs=inputs, flag=flag)
    marker = out / MARKER
    try:
        out.mkdir(parents=True, exist_ok=True)
        listed = set(_listed(marker) or ())
        if not marker.exists() or not set(files) <= listed:
            marker.write_text(json.dumps({"written_by": "pegsn", "files": sorted(listed | set(files))}) + "\n")
    except OSError as error:
        raise PegsnError(f"{flag} {out}: cannot write there ({error.strerror})") from None
    return out


def recover(out: Path, notice: Callable[[str], None] | None = None) -> None:
    """Tidy what killed runs left beside ``out``: put a folder renamed aside back, remove stale staging."""
    say = notice or _notice
    if not out.parent.is_dir():
        return
    name = glob.escape(out.name)
    for path in sorted(out.parent.glob(f".{name}.{ASIDE}-*")) + sorted(out.parent.glob(f".{name}.{STAGE}-*")):
        if _alive(path):
            continue
        if path.name.startswith(f".{out.name}.{ASIDE}-") and not out.exists():
            os.rename(path, out)
            say(f"{out}: restored the previous output, which a run killed while replacing it left in {path.name}")
        else:
            _remove(path)
            say(f"{out}: removed {path.name}, left by a run that was killed")


def _checked_path(out: str | Path, inputs: Iterable[Path], flag: str) -> Path:
    if not str(out).strip():
        raise PegsnError(f"{flag}: empty; name a new folder or file")
    out = Path(out)
    if out.is_symlink():
        raise PegsnError(f"{flag} {out}: is a symbolic link; name the folder or file itself")
    target, cwd = out.resolve(), Path.cwd().resolve()
    if target == cwd or target in cwd.parents:
        raise PegsnError(f"{flag} {out}: is the current folder or holds it; name a new folder")
    for source in inputs:
        source = Path(source).resolve()
        if source == target or target in source.parents:
            raise PegsnError(f"{flag} {out}: is or holds the input {source}; name another place")
    existing = next(path for path in (out, *out.parents) if path.exists())
    if existing != out and not existing.is_dir():
        raise PegsnError(f"{flag} {out}: is inside {existing}, which is a file")
    return out


def _listed(marker: Path) -> list[str] | None:
    """The names a marker lists; None for a marker of an older pegsn (which listed none)."""
    try:
        data = json.loads(marker.read_text())
    except (OSError, ValueError):
        return None
    return [str(name) for name in data.get("files", [])] if isinstance(data, dict) else None


def _foreign(folder: Path) -> str | None:
    """The first entry of ``folder`` that pegsn did not write, or None."""
    entries = sorted(path.name for path in folder.iterdir())
    if not entries:
        return None
    if MARKER not in entries:
        return entries[0]
    listed = _listed(folder / MARKER)
    if listed is None:
        return None
    ours = {MARKER, *listed, *(f".{name}.tmp" for name in listed)}
    for name in entries:
        if name not in ours and not (folder / name / MARKER).is_file():
            return name
    return None


@contextmanager
def _scratch(out: Path, flag: str, make: Callable[[Path], None]) -> Iterator[Path]:
    """A new ``.NAME.pegsn-stage-PID-*`` beside ``out`` (parents made as needed), removed on failure."""
    made = [path for path in reversed(out.parents) if not path.exists()]
    scratch = out.parent / f".{out.name}.{STAGE}-{os.getpid()}-{secrets.token_hex(4)}{out.suffix}"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        make(scratch)
    except OSError as error:
        _remove_empty(made)
        raise PegsnError(f"{flag} {out}: cannot write there ({error.strerror})") from None
    try:
        yield scratch
    except BaseException:
        _remove(scratch)
        _remove_empty(made)
        raise


def _replace(stage: Path, out: Path) -> None:
    """Old renamed aside, new renamed in, old removed; an exception in between puts the old one back."""
    aside = None
    if out.exists():
        aside = out.parent / f".{out.name}.{ASIDE}-{os.getpid()}-{secrets.token_hex(4)}"
        os.rename(out, aside)
    try:
        _between_renames()
        os.rename(stage, out)
    except BaseException:
        if aside is not None and not out.exists():
            os.rename(aside, out)
        raise
    if aside is not None:
        shutil.rmtree(aside)


def _alive(path: Path) -> bool:
    """Whether the process whose id is in a staging name (``...-PID-token``) still runs."""
    try:
        pid = int(path.name.split(f".{STAGE}-" if f".{STAGE}-" in path.name else f".{ASIDE}-")[1].split("-")[0])
    except (IndexError, ValueError):
        return False
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _remove_empty(folders: list[Path]) -> None:
    for folder in reversed(folders):
        try:
            folder.rmdir()
        except OSError:
            return


def _notice(message: str) -> None:
    from pegsn.progress import stderr

    stderr.print(f"pegsn: {message}", markup=False, soft_wrap=True)
