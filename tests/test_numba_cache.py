"""numba's cache keyed on the compiled modules' sources: a kernel that compiles in another module's
function is rebuilt when only that module changes (numba's own cache would run the old one)."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from pegsn.numba_cache import OWNER, key_numba_cache, sources_key

SRC = Path(__file__).resolve().parents[1] / "src"


def _package(tmp_path: Path, keyed: bool) -> Path:
    """A package ``kern``: ``outer.f`` (cached) compiles in ``inner.g``, which returns 1."""
    root = tmp_path / "kern"
    root.mkdir()
    init = "from pathlib import Path\nfrom pegsn.numba_cache import key_numba_cache\nkey_numba_cache(Path(__file__).parent)\n"
    (root / "__init__.py").write_text(init if keyed else "")
    (root / "inner.py").write_text("import numba\n\n@numba.njit(cache=True)\ndef g():\n    return 1\n")
    (root / "outer.py").write_text(textwrap.dedent("""\
        import numba
        from kern.inner import g

        @numba.njit(cache=True)
        def f():
            return g() * 10
        """))
    return root


def _f(tmp_path: Path) -> int:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", OWNER)}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), str(SRC)])
    out = subprocess.run([sys.executable, "-c", "import kern.outer; print(kern.outer.f())"], env=env,
                         capture_output=True, text=True, timeout=240, check=True)
    return int(out.stdout.split()[-1])


def _edit_inner(root: Path) -> None:
    (root / "inner.py").write_text((root / "inner.py").read_text().replace("return 1", "return 2"))


def test_numba_alone_runs_the_old_inlined_function_after_its_module_changes(tmp_path):
    """The defect this module exists for (the control: without the key the second run is stale)."""
    root = _package(tmp_path, keyed=False)
    assert _f(tmp_path) == 10
    _edit_inner(root)
    assert _f(tmp_path) == 10  # outer.py unchanged: numba loads f built with the old g


def test_with_the_key_a_change_to_the_inlined_module_rebuilds_the_kernel(tmp_path):
    root = _package(tmp_path, keyed=True)
    assert _f(tmp_path) == 10
    _edit_inner(root)
    assert _f(tmp_path) == 20


def test_the_key_follows_the_sources_that_use_numba_only(tmp_path):
    (tmp_path / "a.py").write_text("import numba\n")
    (tmp_path / "b.py").write_text("x = 1\n")
    key = sources_key(tmp_path)
    (tmp_path / "b.py").write_text("x = 2\n")
    assert sources_key(tmp_path) == key
    (tmp_path / "a.py").write_text("import numba  # changed\n")
    assert sources_key(tmp_path) != key


def test_a_cache_folder_the_user_set_is_kept_and_one_pegsn_set_for_another_package_is_not(tmp_path, monkeypatch):
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)  # restored after the test
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere/of/mine")
    monkeypatch.delenv(OWNER, raising=False)
    assert key_numba_cache(tmp_path) is None and os.environ["NUMBA_CACHE_DIR"] == "/somewhere/of/mine"
    monkeypatch.setenv(OWNER, "/another/checkout")
    folder = key_numba_cache(tmp_path)
    assert folder == os.environ["NUMBA_CACHE_DIR"] == numba.config.CACHE_DIR
    assert folder.startswith(str(tmp_path.resolve() / "__pycache__" / "numba-"))


def _run(tmp_path: Path, code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", OWNER)}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), str(SRC)])
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=240,
                          check=True).stdout.split()


LOAD = ("import kern.outer, pegsn.numba_cache as c; f = kern.outer.f; c.load([f]);"
        " print(len(f.signatures), f.stats.cache_hits.total(), f())")


def test_load_brings_in_the_cached_overloads_before_the_first_call(tmp_path):
    """``load`` compiles nothing: on an empty cache the kernel stays unloaded until its call compiles
    it; once a run has cached it, ``load`` finds its one overload in the cache before the call."""
    _package(tmp_path, keyed=True)
    assert _run(tmp_path, LOAD) == ["0", "0", "10"]  # nothing cached: the call compiled f
    assert _run(tmp_path, LOAD) == ["1", "1", "10"]  # cached: loaded before the call


def test_load_leaves_what_has_no_cache_index_to_its_first_call():
    """A plain function (what a kernel is under NUMBA_DISABLE_JIT) and an uncached kernel: nothing to
    load, no error."""
    import numba

    from pegsn.numba_cache import load

    uncached = numba.njit(lambda: 1)
    assert load([lambda: 1, uncached]) >= 0.0 and uncached.signatures == []
