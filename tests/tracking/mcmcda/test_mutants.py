"""The power of the MCMCDA tests: deliberate bugs planted in the package (:data:`MUTANTS`), each
with the test that must fail against it, which sits in the test module mirroring the module the bug
is planted in. mutmut does not mutate the numba kernels (decorated functions), so these are planted
by hand: ``PEGSN_MUTANTS=1 pytest tests/tracking/mcmcda -k mutant`` copies the package, plants each
bug in its copy and runs its test there.

Power, shown by mutants: the track switch's reverse without its move-type probability (the defect
of issue 12) and the merge's reverse with ``log(n - 2)`` for ``log(n - 3)``; the merge window holds
tracks of 4, 5 and 6 reports so that the merge's reverse depends on the track's length. Both fail
(run of 2026-12-16, 198 s for the two, most of it compiling). The birth's reverse over ``ntr + 1``
tracks fails the birth-death pair test too (p = 6e-162 over 20,794 chains; 953 s at load 21, past
the suite's 300 s per test, which the mutant's inner run also has). The extension's reverse over
``n2 + 1 - lo`` cuts (a factor of 2 for a track grown to three reports) passes at 20 counts a cell
(p = 0.23 over 2,467 chains): with a min(1, ratio) acceptance the error changes only extensions
that are sometimes rejected, uphill ones such as (0, 1) -> (0, 1, 3), whose cell holds 0.8% of the
posterior. At 200 counts a cell (24,666 chains, 2.5 s) it fails with p = 1.2e-12 (z = -6.2 in that
cell) while the honest chain gives p = 0.82. The two single-scan moves (exchange, replacement) have
their own windows, also with a continuing track; the exchange's reverse doubled (``+ log 2``), the
replacement's reverse over one candidate more, and a chain that ignores the search power ``beta``
(its test: split and merge at beta = 2 against the exact pi^2) each fail (run of 2026-12-16, 241 s
for the three at load 4.5). The replacement also changes a track's start (a report before its
first, its first replaced or dropped): on the ``HEAD`` window (a track without its target's first
two reports) a replacement that never drops a track's first report fails (p below 1e-300 over
18,500 chains; the honest chain 0.041 at the test's seed, 0.90, 0.88 and 0.36 at seeds 8-10).

The partner counts: the switch and the exchange draw a track a, then its partner b among the
n_a tracks it can exchange with, and count both routes to the new pair, 1 / n_a + 1 / n_b. A
count of the same form forward and back cancels in every move that leaves (n_a, n_b) as they
were, as every move does in the crossing windows (two tracks: every count is 1); in the
three-lane windows most moves change them (``test_moves.py``:
:func:`test_the_three_lane_moves_change_the_partner_counts`), and counting only the partner's
partners, ``2 / n_b``, fails both (``PEGSN_MUTANTS=1``; run of 2026-12-16 over 10,465 chains:
p = 1.5e-38 for the exchange, 4e-62 for the switch, the honest chains 0.085 and 0.15; on the
crossing windows the mutant's chains are the honest ones, p = 0.41 and 0.51). Counting only
the first track's, ``2 / n_a``, is no error and no test can fail it: it is the
Metropolis-Hastings ratio n_a / n_a' of the route that drew a first, whose reverse draws a's
new row first, a kernel that keeps the posterior exactly on its own (its transition matrix,
enumerated once on the three-lane window, keeps it to 1e-15 for both moves; its chains give
p = 0.62 and 0.35 at 200 counts a cell, the honest ones 0.37 and 0.40).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

_PAIR_TEST = "test_each_move_pair_keeps_the_exact_posterior"
_PRIOR_TEST = "test_the_chain_keeps_the_posterior_with_continuing_tracks"
#: mutant -> (file under src/pegsn, the line as it is, the line as the mutant has it, the test that
#: must fail (its module in this folder, its name and parameter), the assertion it must fail on)
MUTANTS = {
    "continuing track pays a birth": (
        "tracking/mcmcda/model.py",
        "    birth = 0.0 if anchored else (m.log_birth_t[s] if len(m.log_birth_t) else m.log_birth)\n",
        "    birth = m.log_birth\n",
        "test_model.py::test_a_continuing_track_is_scored_from_its_prior", "assert ours == pytest.approx"),
    "switch reverse without xi": (
        "tracking/mcmcda/moves.py",
        "    return _switch_logq(m, w, tr, ntr, owner, a, b, old_rows[0], old_rows[1])\n",
        "    return _switch_logq(m, w, tr, ntr, owner, a, b, old_rows[0], old_rows[1])"
        " - log_xi(ntr, SWITCH)\n",
        f"test_moves.py::{_PAIR_TEST}[switch]", "assert p_value > 1e-3"),
    "merge reverse log(n - 2)": (
        "tracking/mcmcda/moves.py",
        "    return -math.log(ntr) - math.log(n - 1 - shortest(w, new_rows[0]))\n",
        "    return -math.log(ntr) - math.log(n - shortest(w, new_rows[0]))\n",
        f"test_moves.py::{_PAIR_TEST}[split-merge]", "assert p_value > 1e-3"),
    "split of a continuing track counts lo = 2": (
        "tracking/mcmcda/moves.py",
        "    return -math.log(ntr) - math.log(n - 1 - lo), 1, 2\n",
        "    return -math.log(ntr) - math.log(n - 3), 1, 2\n",
        f"test_moves.py::{_PRIOR_TEST}[split-merge-continuing]", "assert p_value > 1e-3"),
    "birth reverse over ntr + 1 tracks": (
        "tracking/mcmcda/moves.py",
        "    return -math.log(ntr)\n",
        "    return -math.log(ntr + 1)\n",
        f"test_moves.py::{_PAIR_TEST}[birth-death]", "assert p_value > 1e-3"),
    "switch counts only the partner's partners": (
        "tracking/mcmcda/moves.py",
        "            total += 1.0 / n_a + 1.0 / _partners(m, w, tr, ntr, owner, b, c, found)\n",
        "            total += 2.0 / _partners(m, w, tr, ntr, owner, b, c, found)\n",
        f"test_moves.py::{_PAIR_TEST}[switch-three]", "assert p_value > 1e-3"),
    "extension reverse over n2 + 1 - lo cuts": (
        "tracking/mcmcda/moves.py",
        "    return -math.log(ntr) - math.log(n2 - shortest(w, new_rows[0]))\n",
        "    return -math.log(ntr) - math.log(n2 + 1 - shortest(w, new_rows[0]))\n",
        f"test_moves.py::{_PAIR_TEST}[extension-reduction]", "assert p_value > 1e-3"),
    "exchange reverse doubled": (
        "tracking/mcmcda/single_scan.py",
        "    return _exchange_logq(m, w, tr, ntr, owner, a, b, t,"
        " _exchange_partners(m, w, tr, ntr, owner, a, t, found))\n",
        "    return _exchange_logq(m, w, tr, ntr, owner, a, b, t,"
        " _exchange_partners(m, w, tr, ntr, owner, a, t, found)) + 0.6931\n",
        f"test_single_scan.py::{_PAIR_TEST}[exchange]", "assert p_value > 1e-3"),
    "replace never drops a track's first report": (
        "tracking/mcmcda/single_scan.py",
        "    if tr[a, t] >= 0 and _fits(pos, scans, n_obs, v_bar, d_bar, tr, a, t, -1):\n",
        "    if tr[a, t] >= 0 and t > w.scans[_lead(tr[a])]"
        " and _fits(pos, scans, n_obs, v_bar, d_bar, tr, a, t, -1):\n",
        f"test_single_scan.py::{_PAIR_TEST}[replace-head]", "assert p_value > 1e-3"),
    "replace reverse counts one more": (
        "tracking/mcmcda/single_scan.py",
        "    return -math.log(ntr) - math.log(w.T)"
        " - math.log(_replacements(m, w, tr, ntr, owner, a, t, found))\n",
        "    return -math.log(ntr) - math.log(w.T)"
        " - math.log(_replacements(m, w, tr, ntr, owner, a, t, found) + 1)\n",
        f"test_single_scan.py::{_PAIR_TEST}[replace]", "assert p_value > 1e-3"),
    "exchange counts only the partner's partners": (
        "tracking/mcmcda/single_scan.py",
        "    return math.log(1.0 / n_a + 1.0 / n_b) - math.log(ntr) - math.log(w.T)\n",
        "    return math.log(2.0 / n_b) - math.log(ntr) - math.log(w.T)\n",
        f"test_single_scan.py::{_PAIR_TEST}[exchange-three]", "assert p_value > 1e-3"),
    "chain ignores beta": (
        "tracking/mcmcda/chain.py",
        "            log_alpha = m.beta * delta + log_rev - log_fwd\n",
        "            log_alpha = delta + log_rev - log_fwd\n",
        f"test_chain.py::{_PAIR_TEST}[split-merge-beta-2]", "assert p_value > 1e-3"),
}


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.skipif(not os.environ.get("PEGSN_MUTANTS"), reason="mutant runs compile the chain anew "
                    "(a minute or more each); set PEGSN_MUTANTS=1")
@pytest.mark.parametrize("mutant", MUTANTS)
def test_mutant_fails_its_test(mutant, tmp_path):
    """The mutant's test on a copy of the package with the mutant planted must fail."""
    path, line, planted, test, failure = MUTANTS[mutant]
    src = Path(__file__).resolve().parents[3] / "src"
    shutil.copytree(src / "pegsn", tmp_path / "pegsn", ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / "pegsn" / path
    text = target.read_text()
    assert text.count(line) == 1, f"{mutant}: the line to mutate is not in {path} any more"
    target.write_text(text.replace(line, planted))
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "PEGSN_MUTANTS": ""}
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-x", "--timeout=1500",
                          f"{Path(__file__).parent}/{test}"], env=env, capture_output=True, text=True,
                         timeout=1700)
    assert run.returncode == 1 and failure in run.stdout, run.stdout[-3000:]
