"""The HTML replay: its data match the run, and in headless Chromium it loads cleanly and plays."""

import json
import os
import re
import shutil

import numpy as np
import pytest

from pegsn import config
from pegsn.sim import run
from pegsn.viz.replay import replay_data, write_replay

SCREENSHOT = os.environ.get("PEGSN_REPLAY_SCREENSHOT")  # a PNG path: save the page at the game's end to look at
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
EXTENT = {"width": 100.0, "height": 100.0, "obstacles": [(50.0, 50.0, 4.0)]}


@pytest.fixture(scope="module")
def result():
    return run(config.load(overrides=["evaders.count=2", "pursuers.count=2", "sim.duration_s=40"], seed=2))


def test_data_hold_one_frame_per_scan_and_no_nan(result):
    data = replay_data(result, **EXTENT)
    assert len(data["frames"]) == len(result.history.t) + 1  # every scan and the game's end
    assert data["frames"][-1]["t"] == result.duration_s
    assert sum(c["t"] <= data["frames"][-1]["t"] for c in data["captures"]) == result.captured == result.evaders
    assert len(data["nodes"]) == len(result.nodes)
    assert "NaN" not in json.dumps(data)
    assert data["obstacles"] == [[50.0, 50.0, 4.0]]
    assert len(data["reports"]) == len(result.history.report_t)
    assert sum(r[3] for r in data["reports"]) == int(result.history.report_false.sum()) > 0  # false alarms kept apart
    k = len(data["frames"]) // 2
    np.testing.assert_allclose(data["frames"][k]["pursuers"], result.history.pursuer_position[k], atol=0.01)


def test_page_is_self_contained(result, tmp_path):
    page = write_replay(result, tmp_path / "replay.html", **EXTENT).read_text()
    assert not re.search(r"(src|href)=\"(https?:)?//", page)
    assert "__DATA__" not in page


def test_page_in_headless_chromium(result, tmp_path):
    if CHROMIUM is None:
        pytest.skip("NOT TESTED: no Chromium on this machine; install Debian's `chromium` (.ci/run does)")
    from playwright.sync_api import sync_playwright

    page_path = write_replay(result, tmp_path / "replay.html", **EXTENT)
    errors = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=[
            "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"])
        page = browser.new_page()
        page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(page_path.as_uri())
        frames = len(result.history.with_end().t)
        assert frames == len(result.history.t) + 1  # the fixture's game ends between two scans
        assert page.evaluate("window.replay.frames") == frames
        before = page.locator("canvas").screenshot()
        page.locator("#slider").fill(str(frames - 1))
        assert page.evaluate("window.replay.frame") == frames - 1
        last = page.locator("#frame").inner_text()
        assert f"t = {result.duration_s:.1f} s" in last  # the game's end, between scans here
        assert f"captured {result.captured}" in last and result.captured == result.evaders
        full = page.locator("canvas").screenshot()
        assert full != before
        for layer in ("tracks", "trails", "detections", "false", "obstacles"):  # each toggle redraws the scene
            page.locator(f"#layer-{layer}").uncheck()
            assert page.evaluate(f"window.replay.layers[{layer!r}]") is False
        assert page.locator("canvas").screenshot() != full
        for layer in ("tracks", "trails", "detections", "false", "obstacles"):
            page.locator(f"#layer-{layer}").check()
        assert page.locator("canvas").screenshot() == full
        assert "false alarms" in page.locator("#legend").inner_text()
        if SCREENSHOT:  # the game's end, then a frame in the middle of the chase
            page.screenshot(path=SCREENSHOT.replace(".png", "-end.png"), full_page=True)
            page.locator("#slider").fill(str(frames // 2))
            page.screenshot(path=SCREENSHOT.replace(".png", "-middle.png"), full_page=True)
        page.locator("#slider").fill("0")
        page.locator("#play").click()
        page.wait_for_function("window.replay.frame >= 3", timeout=5000)
        browser.close()
    assert errors == []
