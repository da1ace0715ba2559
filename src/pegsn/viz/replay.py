"""A self-contained HTML replay of a game: one file, no server, no network access.

The page draws, scan by scan, the sensor network, the true evaders, the tracks with
their 2-sigma covariance ellipses, the pursuers with their references and assignments,
and the captures; it has play / pause, a speed choice and a time slider. The data sit
in the page as JSON; ``window.replay`` exposes ``frames`` and ``frame`` for tests.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pegsn.sim.result import GameResult


def _rounded(array: np.ndarray, digits: int = 2) -> list:
    """Nested lists with NaN as null (JSON has no NaN)."""
    values = np.round(np.asarray(array, dtype=float), digits)
    return [_rounded(row, digits) for row in values] if values.ndim > 1 else [
        None if np.isnan(v) else float(v) for v in values]


def replay_data(result: GameResult, *, width: float, height: float) -> dict:
    """The JSON the page plays: one entry per scan."""
    history = result.history.with_end()
    frames = []
    for k, t in enumerate(history.t):
        mine = history.track_scan == k
        frames.append({
            "t": float(t),
            "evaders": _rounded(history.evader_position[k]),
            "pursuers": _rounded(history.pursuer_position[k]),
            "references": _rounded(history.reference_position[k]),
            "assignment": [int(a) for a in history.assignment[k]],
            "tracks": [{"id": int(i), "x": _rounded(s[:2]), "cov": _rounded(c, 3)}
                       for i, s, c in zip(history.track_id[mine], history.track_state[mine],
                                          history.track_covariance[mine])],
        })
    return {
        "width": width,
        "height": height,
        "seed": result.seed,
        "nodes": _rounded(result.nodes, 1),
        "supernodes": [int(i) for i in result.supernodes],
        "captures": [{"t": t, "pursuer": p, "evader": e, "x": _rounded(history.pursuer_position_at(t, p))}
                     for t, p, e in result.captures],
        "frames": frames,
    }


def write_replay(result: GameResult, path: str | Path, *, width: float, height: float) -> Path:
    """Write the replay page for ``result`` to ``path``."""
    data = json.dumps(replay_data(result, width=width, height=height), separators=(",", ":"))
    path = Path(path)
    path.write_text(_PAGE.replace("__DATA__", data.replace("</", "<\\/")))
    return path


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>pegsn replay</title>
<style>
 body { font: 14px sans-serif; margin: 12px; color: #222; }
 #controls { display: flex; gap: 10px; align-items: center; margin-bottom: 8px; }
 #slider { width: 420px; }
 canvas { border: 1px solid #bbb; }
 .key span { display: inline-block; width: 10px; height: 10px; margin: 0 4px 0 12px; }
</style></head>
<body>
<div id="controls">
 <button id="play">play</button>
 <label>speed <select id="speed"><option>0.5</option><option selected>1</option><option>2</option>
 <option>5</option><option>10</option></select> scans / 0.2 s</label>
 <input id="slider" type="range" min="0" value="0">
 <span id="frame"></span>
</div>
<canvas id="scene" width="640" height="640"></canvas>
<div class="key"><span style="background:#c33"></span>evaders (truth)<span style="background:#e80"></span>tracks (2-sigma)
<span style="background:#27c"></span>pursuers<span style="background:#9bd"></span>references<span style="background:#000"></span>captures</div>
<script>
"use strict";
const data = __DATA__;
const canvas = document.getElementById("scene"), ctx = canvas.getContext("2d");
const slider = document.getElementById("slider"), label = document.getElementById("frame");
const button = document.getElementById("play"), speed = document.getElementById("speed");
const sx = canvas.width / data.width, sy = canvas.height / data.height;
const X = x => x * sx, Y = y => canvas.height - y * sy;
window.replay = { frames: data.frames.length, frame: 0, playing: false };
slider.max = data.frames.length - 1;

function dot(x, y, r, fill, stroke) {
  ctx.beginPath(); ctx.arc(X(x), Y(y), r, 0, 2 * Math.PI);
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
}
function ellipse(x, y, cov) {  // 2-sigma ellipse of a 2x2 covariance
  const a = cov[0][0], b = cov[0][1], c = cov[1][1];
  const mean = (a + c) / 2, diff = Math.sqrt(((a - c) / 2) ** 2 + b * b);
  const l1 = mean + diff, l2 = Math.max(mean - diff, 0), angle = 0.5 * Math.atan2(2 * b, a - c);
  ctx.beginPath();
  ctx.ellipse(X(x), Y(y), 2 * Math.sqrt(l1) * sx, 2 * Math.sqrt(l2) * sy, -angle, 0, 2 * Math.PI);
  ctx.strokeStyle = "#e80"; ctx.stroke();
}
function draw(k) {
  const f = data.frames[k];
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  data.nodes.forEach(n => dot(n[0], n[1], 1.5, null, "#ccc"));
  data.supernodes.forEach(i => dot(data.nodes[i][0], data.nodes[i][1], 4, "#888"));
  f.tracks.forEach(tr => { ellipse(tr.x[0], tr.x[1], tr.cov); dot(tr.x[0], tr.x[1], 2.5, "#e80"); });
  f.pursuers.forEach((p, i) => {
    const r = f.references[i];
    if (f.assignment[i] >= 0) {
      ctx.beginPath(); ctx.moveTo(X(p[0]), Y(p[1])); ctx.lineTo(X(r[0]), Y(r[1]));
      ctx.strokeStyle = "#9bd"; ctx.setLineDash([4, 3]); ctx.stroke(); ctx.setLineDash([]);
    }
    ctx.fillStyle = "#27c"; ctx.fillRect(X(p[0]) - 4, Y(p[1]) - 4, 8, 8);
  });
  f.evaders.forEach(e => { if (e[0] !== null) dot(e[0], e[1], 6, null, "#c33"); });
  data.captures.filter(c => c.t <= f.t + 1e-9).forEach(c => {
    ctx.fillStyle = "#000"; ctx.font = "20px sans-serif"; ctx.fillText("*", X(c.x[0]) - 5, Y(c.x[1]) + 8);
  });
  label.textContent = "t = " + f.t.toFixed(1) + " s, scan " + (k + 1) + " / " + data.frames.length
    + ", captured " + data.captures.filter(c => c.t <= f.t + 1e-9).length;
  window.replay.frame = k;
}
let timer = null;
function tick() {
  const next = Math.min(window.replay.frame + Number(speed.value), data.frames.length - 1);
  slider.value = Math.round(next); draw(Math.round(next));
  if (next >= data.frames.length - 1) stop();
}
function stop() { clearInterval(timer); timer = null; button.textContent = "play"; window.replay.playing = false; }
button.addEventListener("click", () => {
  if (timer) { stop(); return; }
  if (window.replay.frame >= data.frames.length - 1) draw(0);
  timer = setInterval(tick, 200); button.textContent = "pause"; window.replay.playing = true;
});
slider.addEventListener("input", () => draw(Number(slider.value)));
draw(0);
</script></body></html>
"""
