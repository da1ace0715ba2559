"""The documentation's runnable parts: the tutorial's script runs and its printed numbers are the page's."""

import runpy
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_the_tutorial_script_runs_and_prints_what_the_page_shows(capsys):
    runpy.run_path(str(DOCS / "examples" / "min_sum_assigner.py"), run_name="__main__")
    printed = capsys.readouterr().out.strip().splitlines()
    page = (DOCS / "tutorial.md").read_text()
    assert len(printed) == 5 and all(line in page for line in printed)
