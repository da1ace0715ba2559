"""Mutation testing of the core modules with mutmut, one module at a time (``make mutation``).

Each module is mutated in its own scratch copy of the tree (``mutation/NAME/``), and each of its
mutants is run against only the tests that cover it: the module's own tests (mutmut's stats run
then narrows them to the tests that call the mutated function). The score per module is written to
``mutation/scores.json`` and the survivors, with their diffs, to ``mutation/NAME.survivors.txt``.
The README lists the scores and which survivors are equivalent mutants.

Run: ``.venv/bin/python tests/mutation.py [NAME ...]`` (all modules by default), niced.

``tests/mutation.py --resume NAME`` scores, in the scratch tree of an earlier run of ``NAME``, the
mutants that run did not reach (mutmut's "not checked": a run stopped for time), in one process:
each against the tests added since in the mirrored test module, then those that cover its function
(mutmut's stats, the quickest first). Verdicts go to ``mutation/NAME.resumed.txt`` as they come,
so a stopped resume resumes too; the module's score and survivors are rewritten with every verdict.

``tests/mutation.py --recheck NAME`` runs each survivor of the last run of ``NAME`` again, against
the tests added since that run (copied into the scratch tree; every test the run knew passed on
it already) in the test module that mirrors the mutated module (``pegsn/a/b.py`` ->
``tests/a/test_b.py``, ``__init__`` -> ``test_init.py``; the module's whole selection where there is
none): the survivors that new tests kill are recorded as ``killed_since`` in ``scores.json``, and
``NAME.survivors.txt`` keeps the rest.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "mutation"

#: the capture rule's and the safety counter's tests, without the 20 recorded games (they cover the loop)
GAME_TESTS = ["tests/sim/test_game.py", "--deselect",
              "tests/sim/test_game.py::test_results_are_bit_identical_to_the_recorded_games"]

#: name -> (files to mutate, the tests that cover them, the mutant names to run: globs, or none for all)
MODULES: dict[str, tuple[list[str], list[str], list[str]]] = {
    "control": (["src/pegsn/control/*"], ["tests/control"], []),
    "assignment": (["src/pegsn/assignment/*"], ["tests/assignment"], []),
    "tracking.metrics": (["src/pegsn/tracking/metrics.py"], ["tests/tracking/test_metrics.py"], []),
    "network.transport": (["src/pegsn/network/transport.py"],
                          ["tests/network/test_transport.py", "tests/network/test_sensor_network.py"], []),
    "network.sensing": (["src/pegsn/network/sensing.py"],
                        ["tests/network/test_sensing.py", "tests/network/test_fusion.py"], []),
    "capture rule": (["src/pegsn/sim/game.py"], GAME_TESTS,
                     ["pegsn.sim.game.x*captures_at*", "pegsn.sim.game.x*SafetyCounter*"]),
    "tracking.mcmcda": (["src/pegsn/tracking/mcmcda/*"], ["tests/tracking/mcmcda"], []),
}


def _config(only: list[str], tests: list[str]) -> str:
    quoted = lambda items: "[" + ", ".join(json.dumps(item) for item in items) + "]"  # noqa: E731
    return ("\n[tool.mutmut]\nsource_paths = [\"src/pegsn\"]\n"
            f"only_mutate = {quoted(only)}\npytest_add_cli_args_test_selection = {quoted(tests)}\n"
            "pytest_add_cli_args = [\"-p\", \"no:cacheprovider\", \"-q\", \"-x\"]\n")


#: mutants run at once: one, on a machine whose cores are shared
MAX_CHILDREN = 1


def statuses(name: str, work: Path, env: dict[str, str]) -> dict[str, str]:
    """mutmut's verdict on each of the module's mutants (killed, survived, not checked, ...)."""
    names = MODULES[name][2]
    listing = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=work, env=env,
                             capture_output=True, text=True, check=False).stdout
    status = dict(re.findall(r"^\s*(\S+): (\w[\w ]*)$", listing, flags=re.M))
    if names:
        pattern = re.compile("|".join(glob.replace(".", r"\.").replace("*", ".*") for glob in names))
        status = {key: value for key, value in status.items() if pattern.fullmatch(key)}
    return status


def run_module(name: str) -> dict:
    """Mutate one module in a scratch tree; return its counts and write its survivors."""
    only, tests, names = MODULES[name]
    work = OUT / name.replace(" ", "-")
    shutil.rmtree(work, ignore_errors=True)
    (OUT / f"{work.name}.resumed.txt").unlink(missing_ok=True)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc")
    for folder in ("src", "tests"):
        shutil.copytree(ROOT / folder, work / folder, ignore=ignore)
    (work / "pyproject.toml").write_text((ROOT / "pyproject.toml").read_text() + _config(only, tests))
    env = {**os.environ, "PYTHONPATH": str(work / "src")}
    with open(work / "run.log", "w") as log:
        subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(MAX_CHILDREN), *names],
                       cwd=work, env=env, check=False, stdout=log, stderr=log)
    return score(name)


def score(name: str, killed_since: tuple[str, ...] = ()) -> dict:
    """The module's counts over mutmut's verdicts and those of a resume; writes its survivors (less
    those ``killed_since`` by later tests). A timeout or a crash fails the mutant's tests: killed."""
    work = OUT / name.replace(" ", "-")
    env = {**os.environ, "PYTHONPATH": str(work / "src")}
    status = statuses(name, work, env) | resumed(name)
    counts: dict[str, int] = {}
    for value in status.values():
        counts[value] = counts.get(value, 0) + 1
    survivors = sorted(key for key, value in status.items() if value == "survived" and key not in killed_since)
    with open(OUT / f"{work.name}.survivors.txt", "w") as out:
        for key in survivors:
            diff = subprocess.run([sys.executable, "-m", "mutmut", "show", key], cwd=work, env=env,
                                  capture_output=True, text=True).stdout
            out.write(f"## {key}\n{diff}\n")
    killed = sum(counts.get(verdict, 0) for verdict in ("killed", "timeout", "segfault"))
    unscored = sorted({key.rsplit("__mutmut_", 1)[0] for key, value in status.items() if value == "not checked"})
    scored = len(status) - counts.get("not checked", 0)
    return {"module": name, "mutants": len(status), "scored": scored, "killed": killed,
            "survived": len(survivors), "counts": counts, "score": killed / scored if scored else None,
            "not_scored": unscored, "killed_since": list(killed_since)}


def resumed(name: str) -> dict[str, str]:
    """The verdicts of ``--resume`` runs of ``name`` so far (mutant -> killed or survived)."""
    path = OUT / f"{name.replace(' ', '-')}.resumed.txt"
    return dict(line.split() for line in path.read_text().splitlines()) if path.exists() else {}


def resume(name: str) -> None:
    """Score the mutants the last run of ``name`` did not reach, in its scratch tree (module docstring)."""
    tests = MODULES[name][1]
    work = OUT / name.replace(" ", "-")
    mutants = work / "mutants"
    shutil.rmtree(mutants / "tests")
    shutil.copytree(ROOT / "tests", mutants / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(mutants / "src"), "MUTANT_UNDER_TEST": ""}
    stats = json.loads((mutants / "mutmut-stats.json").read_text())
    listed = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", *tests],
                            cwd=mutants, env=env, capture_output=True, text=True, check=False).stdout
    collected = [line for line in listed.splitlines() if "::" in line]
    duration = stats["duration_by_test"]
    done = resumed(name)
    status = statuses(name, work, {**os.environ, "PYTHONPATH": str(work / "src")})
    plan = {}
    for key in sorted(key for key, value in status.items() if value == "not checked" and key not in done):
        covering = set(stats["tests_by_mangled_function_name"].get(key.rsplit("__mutmut_", 1)[0], ()))
        mirrored = mirrored_tests(key, tests)
        plan[key] = ([t for t in collected if t not in duration and t.split("::")[0] in mirrored]  # new: first
                     + sorted((t for t in collected if t in covering), key=lambda t: duration.get(t, 0.0)))
    (mutants / "plan.json").write_text(json.dumps(plan))
    subprocess.run([sys.executable, __file__, "--kill", "plan.json", str(OUT / f"{work.name}.resumed.txt")],
                   cwd=mutants, env=env, check=False)
def mirrored_tests(key: str, selection: list[str]) -> list[str]:
    """The test module that mirrors a mutant's module (``pegsn.a.b.x_f__mutmut_3`` -> tests/a/test_b.py)."""
    parts = key.split(".")
    module = parts[1:next(k for k, part in enumerate(parts) if part.startswith("x"))]
    folder = ROOT / "tests" / Path(*module)
    path = folder / "test_init.py" if folder.is_dir() else ROOT / "tests" / Path(*module[:-1]) / f"test_{module[-1]}.py"
    return [str(path.relative_to(ROOT))] if path.exists() else selection


def recheck(name: str) -> dict:
    """Run the last run's survivors of ``name`` against the current tests; update its survivors file."""
    only, tests, _ = MODULES[name]
    work = OUT / name.replace(" ", "-")
    shutil.rmtree(work / "mutants" / "tests")
    shutil.copytree(ROOT / "tests", work / "mutants" / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    survivors = re.findall(r"^## (\S+)$", (OUT / f"{work.name}.survivors.txt").read_text(), flags=re.M)
    known = set(json.loads((work / "mutants" / "mutmut-stats.json").read_text())["duration_by_test"])
    env = {**os.environ, "PYTHONPATH": str(work / "mutants" / "src"), "MUTANT_UNDER_TEST": ""}
    new_tests: dict[tuple[str, ...], list[str]] = {}
    plan = {}
    for key in survivors:
        where = tuple(mirrored_tests(key, tests))
        if where not in new_tests:
            listed = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                                     *where], cwd=work / "mutants", env=env, capture_output=True, text=True,
                                    check=False).stdout
            new_tests[where] = [line for line in listed.splitlines() if "::" in line and line not in known]
        if new_tests[where]:
            plan[key] = new_tests[where]
    plan = dict(sorted(plan.items(), key=lambda item: len(item[1])))  # the quickest checks first
    (work / "mutants" / "recheck-progress.txt").unlink(missing_ok=True)
    (work / "mutants" / "plan.json").write_text(json.dumps(plan))
    done = subprocess.run([sys.executable, __file__, "--kill", "plan.json"], cwd=work / "mutants", env=env,
                          capture_output=True, text=True, check=False)
    killed = json.loads(done.stdout.strip().splitlines()[-1]) if done.returncode == 0 else []
    still = [key for key in survivors if key not in killed]
    env = {**os.environ, "PYTHONPATH": str(work / "src")}
    with open(OUT / f"{work.name}.survivors.txt", "w") as out:
        for key in still:
            diff = subprocess.run([sys.executable, "-m", "mutmut", "show", key], cwd=work, env=env,
                                  capture_output=True, text=True).stdout
            out.write(f"## {key}\n{diff}\n")
    return {"killed_since": killed, "survived": len(still)}


def kill(plan: dict[str, list[str]], progress_path: str = "recheck-progress.txt") -> list[str]:
    """In a scratch tree's ``mutants/`` folder: run each mutant's tests in this one process (the
    mutant switched by mutmut's trampoline, not by a new interpreter); the mutants they kill. One
    line per mutant is appended to ``progress_path`` as it is done (a mutant with no test: "no tests")."""
    import contextlib
    import io

    import pytest
    from mutmut.mutation.trampoline import set_mutant_under_test

    killed = []
    with open(progress_path, "a") as progress:
        for key, node_ids in plan.items():
            status = None
            if node_ids:
                set_mutant_under_test(key)
                with contextlib.redirect_stdout(io.StringIO()):
                    status = pytest.main([*node_ids, "-x", "-q", "-p", "no:cacheprovider"])
            if status:
                killed.append(key)
            progress.write(f"{key} {'no-tests' if status is None else 'killed' if status else 'survived'}\n")
            progress.flush()
    set_mutant_under_test("")
    return killed


def main(argv: list[str]) -> int:
    if argv[:1] == ["--kill"]:
        print(json.dumps(kill(json.loads(Path(argv[1]).read_text()), *argv[2:])))
        return 0
    OUT.mkdir(exist_ok=True)
    scores_path = OUT / "scores.json"
    again, resuming = argv[:1] == ["--recheck"], argv[:1] == ["--resume"]
    for name in (argv[1:] if again or resuming else argv) or list(MODULES):
        if resuming:
            resume(name)
            earlier = json.loads(scores_path.read_text())[name]
            entry = score(name, tuple(earlier.get("killed_since", ())))
        else:
            entry = recheck(name) if again else run_module(name)
        scores = json.loads(scores_path.read_text()) if scores_path.exists() else {}  # read late: runs may overlap
        if again:
            entry = {**scores[name], "survived": entry["survived"],
                     "killed_since": scores[name].get("killed_since", []) + entry["killed_since"]}
        scores[name] = entry
        print(json.dumps(entry), flush=True)
        scores_path.write_text(json.dumps(scores, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
