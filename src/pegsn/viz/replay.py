"""A self-contained HTML replay of a game: one file, no server, no network access.

The page draws, frame by frame (every scan, then the game's end), the region with axes in
metres, the sensor network, the obstacles, the true evaders (solid red discs, with their
trails), the tracks (dashed orange 2-sigma ellipses, numbered), the reports that reached the
base station during the last scan (true detections and false alarms told apart), the pursuers
(numbered squares with trails, a line to their reference), and the captures. Every layer can be
switched on and off; play / pause, a speed choice and a time slider. The data sit in the page
as JSON; ``window.replay`` exposes ``frames``, ``frame`` and ``layers`` for tests.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pegsn.sim.result import GameResult


def _rounded(array: np.ndarray, digits: int = 2) -> list:
    """Nested lists with NaN as null (JSON has no NaN)."""
    values = np.round(np.asarray(array, dtype=float), digits)
    return [_rounded(row, digits) for row in values] if values.ndim > 1 else [
        None if np.isnan(v) else float(v) for v in values]


def replay_data(result: GameResult, *, width: float, height: float,
                obstacles: Sequence[tuple[float, float, float]] = ()) -> dict:
    """The JSON the page plays: one entry per frame (every scan, then the game's end)."""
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
        "evader_count": result.evaders,
        "nodes": _rounded(result.nodes, 1),
        "supernodes": [int(i) for i in result.supernodes],
        "obstacles": [[float(v) for v in obstacle] for obstacle in obstacles],
        "reports": [[round(float(t), 3), *_rounded(x), bool(false)]
                    for t, x, false in zip(history.report_t, history.report_position, history.report_false)],
        "captures": [{"t": t, "pursuer": p, "evader": e, "x": _rounded(history.pursuer_position_at(t, p))}
                     for t, p, e in result.captures],
        "frames": frames,
    }


def write_replay(result: GameResult, path: str | Path, *, width: float, height: float,
                 obstacles: Sequence[tuple[float, float, float]] = ()) -> Path:
    """Write the replay page for ``result`` to ``path``."""
    data = json.dumps(replay_data(result, width=width, height=height, obstacles=obstacles), separators=(",", ":"))
    path = Path(path)
    path.write_text(_PAGE.replace("__DATA__", data.replace("</", "<\\/")))
    return path


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>pegsn replay</title>
<style>
 body { font: 14px sans-serif; margin: 12px; color: #222; }
 #controls { display: flex; gap: 10px; align-items: center; margin-bottom: 8px; }
 #slider { width: 420px; }
 #main { display: flex; gap: 16px; align-items: flex-start; }
 canvas { border: 1px solid #bbb; }
 #legend label { display: flex; align-items: center; gap: 6px; margin: 3px 0; cursor: pointer; }
 #legend svg { width: 22px; height: 14px; }
 #legend h3 { font-size: 14px; margin: 0 0 6px 0; }
</style></head>
<body>
<div id="controls">
 <button id="play">play</button>
 <label>speed <select id="speed"><option>0.5</option><option selected>1</option><option>2</option>
 <option>5</option><option>10</option></select> frames / 0.2 s</label>
 <input id="slider" type="range" min="0" value="0">
 <span id="frame"></span>
</div>
<div id="main">
<canvas id="scene" width="720" height="720"></canvas>
<div id="legend"><h3>show</h3>
 <label><input type="checkbox" id="layer-nodes" checked><svg><circle cx="7" cy="7" r="2.5" fill="none" stroke="#bbb"/>
  <circle cx="16" cy="7" r="4" fill="#888"/></svg>sensor nodes, supernodes</label>
 <label><input type="checkbox" id="layer-obstacles" checked><svg><circle cx="11" cy="7" r="6" fill="#cfcfcf" stroke="#777"/></svg>obstacles</label>
 <label><input type="checkbox" id="layer-detections" checked><svg><circle cx="11" cy="7" r="2.5" fill="#2a2"/></svg>reports: true detections (last scan)</label>
 <label><input type="checkbox" id="layer-false" checked><svg><path d="M7 3 L15 11 M15 3 L7 11" stroke="#a0a" stroke-width="1.5"/></svg>reports: false alarms (last scan)</label>
 <label><input type="checkbox" id="layer-truth" checked><svg><circle cx="11" cy="7" r="5" fill="#d22"/></svg>evaders (truth)</label>
 <label><input type="checkbox" id="layer-tracks" checked><svg><ellipse cx="11" cy="7" rx="9" ry="5" fill="none" stroke="#e80" stroke-dasharray="3,2" stroke-width="1.5"/>
  <path d="M8 7 L14 7 M11 4 L11 10" stroke="#e80" stroke-width="1.5"/></svg>tracks (estimate, 2-sigma)</label>
 <label><input type="checkbox" id="layer-pursuers" checked><svg><rect x="6" y="2" width="10" height="10" fill="#27c"/></svg>pursuers</label>
 <label><input type="checkbox" id="layer-references" checked><svg><path d="M2 7 L20 7" stroke="#27c" stroke-dasharray="4,3"/></svg>pursuer to its reference</label>
 <label><input type="checkbox" id="layer-trails" checked><svg><path d="M2 10 Q11 0 20 8" stroke="#d22" fill="none" stroke-width="1.5"/>
  <path d="M2 12 Q11 4 20 12" stroke="#27c" fill="none"/></svg>trails (truth, pursuers)</label>
 <label><input type="checkbox" id="layer-captures" checked><svg><text x="5" y="14" font-size="16">&#9733;</text></svg>captures</label>
</div></div>
<script>
"use strict";
const data = __DATA__;
const canvas = document.getElementById("scene"), ctx = canvas.getContext("2d");
const slider = document.getElementById("slider"), label = document.getElementById("frame");
const button = document.getElementById("play"), speed = document.getElementById("speed");
const margin = { left: 56, right: 14, top: 14, bottom: 48 };
const scale = Math.min((canvas.width - margin.left - margin.right) / data.width,
                       (canvas.height - margin.top - margin.bottom) / data.height);
const X = x => margin.left + x * scale, Y = y => margin.top + (data.height - y) * scale;
const layers = {};
document.querySelectorAll("#legend input").forEach(box => {
  layers[box.id.slice(6)] = box.checked;
  box.addEventListener("change", () => { layers[box.id.slice(6)] = box.checked; draw(window.replay.frame); });
});
window.replay = { frames: data.frames.length, frame: 0, playing: false, layers: layers };
slider.max = data.frames.length - 1;

function niceStep(span) {  // 1, 2 or 5 times a power of ten, for about 5-10 ticks
  const raw = span / 8, power = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map(m => m * power).find(s => s >= raw);
}
function axes() {
  ctx.strokeStyle = "#444"; ctx.lineWidth = 1;
  ctx.strokeRect(X(0), Y(data.height), data.width * scale, data.height * scale);
  ctx.fillStyle = "#222"; ctx.font = "12px sans-serif";
  const step = niceStep(Math.max(data.width, data.height));
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (let x = 0; x <= data.width + 1e-9; x += step) {
    ctx.beginPath(); ctx.moveTo(X(x), Y(0)); ctx.lineTo(X(x), Y(0) + 5); ctx.stroke();
    ctx.fillText(String(x), X(x), Y(0) + 7);
  }
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (let y = 0; y <= data.height + 1e-9; y += step) {
    ctx.beginPath(); ctx.moveTo(X(0), Y(y)); ctx.lineTo(X(0) - 5, Y(y)); ctx.stroke();
    ctx.fillText(String(y), X(0) - 7, Y(y));
  }
  ctx.textAlign = "center"; ctx.textBaseline = "alphabetic";
  ctx.fillText("x [m]", X(data.width / 2), canvas.height - 8);
  ctx.save(); ctx.translate(14, Y(data.height / 2)); ctx.rotate(-Math.PI / 2); ctx.fillText("y [m]", 0, 0);
  ctx.restore(); ctx.textAlign = "start";
}
function dot(x, y, r, fill, stroke) {
  ctx.beginPath(); ctx.arc(X(x), Y(y), r, 0, 2 * Math.PI);
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
}
function cross(x, y, r, colour) {
  ctx.beginPath(); ctx.moveTo(X(x) - r, Y(y) - r); ctx.lineTo(X(x) + r, Y(y) + r);
  ctx.moveTo(X(x) + r, Y(y) - r); ctx.lineTo(X(x) - r, Y(y) + r);
  ctx.strokeStyle = colour; ctx.lineWidth = 1.5; ctx.stroke(); ctx.lineWidth = 1;
}
function ellipse(x, y, cov) {  // 2-sigma ellipse of a 2x2 covariance, dashed
  const a = cov[0][0], b = cov[0][1], c = cov[1][1];
  const mean = (a + c) / 2, diff = Math.sqrt(((a - c) / 2) ** 2 + b * b);
  const l1 = mean + diff, l2 = Math.max(mean - diff, 0), angle = 0.5 * Math.atan2(2 * b, a - c);
  ctx.beginPath();
  ctx.ellipse(X(x), Y(y), Math.max(2 * Math.sqrt(l1) * scale, 3), Math.max(2 * Math.sqrt(l2) * scale, 3), -angle,
              0, 2 * Math.PI);
  ctx.strokeStyle = "#e80"; ctx.lineWidth = 1.5; ctx.setLineDash([5, 3]); ctx.stroke();
  ctx.setLineDash([]); ctx.lineWidth = 1;
}
function trail(k, pick, colour, width) {  // a path over frames 0..k, broken where the object is absent
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.beginPath();
  let drawing = false;
  for (let i = 0; i <= k; i++) {
    const p = pick(data.frames[i]);
    if (!p || p[0] === null) { drawing = false; continue; }
    if (drawing) ctx.lineTo(X(p[0]), Y(p[1])); else ctx.moveTo(X(p[0]), Y(p[1]));
    drawing = true;
  }
  ctx.stroke(); ctx.lineWidth = 1;
}
function capturedBy(t) { return data.captures.filter(c => c.t <= t + 1e-9); }
function draw(k) {
  const f = data.frames[k], before = k > 0 ? data.frames[k - 1].t : -Infinity;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  axes();
  ctx.save(); ctx.beginPath(); ctx.rect(X(0), Y(data.height), data.width * scale, data.height * scale); ctx.clip();
  if (layers.nodes) {
    data.nodes.forEach(n => dot(n[0], n[1], 1.5, null, "#bbb"));
    data.supernodes.forEach(i => dot(data.nodes[i][0], data.nodes[i][1], 4, "#888"));
  }
  if (layers.obstacles) data.obstacles.forEach(o => {
    ctx.beginPath(); ctx.arc(X(o[0]), Y(o[1]), o[2] * scale, 0, 2 * Math.PI);
    ctx.fillStyle = "#cfcfcf"; ctx.fill(); ctx.strokeStyle = "#777"; ctx.stroke();
  });
  const recent = data.reports.filter(r => r[0] > before + 1e-9 && r[0] <= f.t + 1e-9);
  if (layers.trails) {
    f.evaders.forEach((_, j) => trail(k, g => g.evaders[j], "#d22", 2));
    f.pursuers.forEach((_, i) => trail(k, g => g.pursuers[i], "#27c", 1));
  }
  if (layers.tracks) f.tracks.forEach(tr => {
    ellipse(tr.x[0], tr.x[1], tr.cov);
    ctx.strokeStyle = "#e80"; ctx.lineWidth = 1.5; ctx.beginPath();
    ctx.moveTo(X(tr.x[0]) - 5, Y(tr.x[1])); ctx.lineTo(X(tr.x[0]) + 5, Y(tr.x[1]));
    ctx.moveTo(X(tr.x[0]), Y(tr.x[1]) - 5); ctx.lineTo(X(tr.x[0]), Y(tr.x[1]) + 5); ctx.stroke(); ctx.lineWidth = 1;
    ctx.fillStyle = "#b60"; ctx.font = "11px sans-serif"; ctx.fillText("T" + tr.id, X(tr.x[0]) + 6, Y(tr.x[1]) - 6);
  });
  if (layers.truth) f.evaders.forEach(e => { if (e[0] !== null) dot(e[0], e[1], 5, "#d22"); });
  if (layers.detections) recent.filter(r => !r[3]).forEach(r => dot(r[1], r[2], 2.5, "#2a2", "#fff"));
  if (layers["false"]) recent.filter(r => r[3]).forEach(r => cross(r[1], r[2], 3, "#a0a"));
  f.pursuers.forEach((p, i) => {
    const r = f.references[i];
    if (layers.references && f.assignment[i] >= 0) {
      ctx.beginPath(); ctx.moveTo(X(p[0]), Y(p[1])); ctx.lineTo(X(r[0]), Y(r[1]));
      ctx.strokeStyle = "#27c"; ctx.setLineDash([4, 3]); ctx.stroke(); ctx.setLineDash([]);
    }
    if (layers.pursuers) {
      ctx.fillStyle = "#27c"; ctx.fillRect(X(p[0]) - 5, Y(p[1]) - 5, 10, 10);
      ctx.fillStyle = "#124"; ctx.font = "11px sans-serif"; ctx.fillText("P" + i, X(p[0]) + 7, Y(p[1]) + 12);
    }
  });
  const done = capturedBy(f.t);
  if (layers.captures) done.forEach(c => {
    ctx.fillStyle = "#000"; ctx.font = "20px sans-serif"; ctx.fillText("\\u2605", X(c.x[0]) - 8, Y(c.x[1]) + 7);
  });
  ctx.restore();
  const last = k === data.frames.length - 1;
  label.textContent = "t = " + f.t.toFixed(1) + " s, " + (last ? "game's end" : "scan " + (k + 1)) + " (frame "
    + (k + 1) + " / " + data.frames.length + "), captured " + done.length + " of " + data.evader_count
    + ", " + f.tracks.length + " tracks, reports " + recent.filter(r => !r[3]).length + " true + "
    + recent.filter(r => r[3]).length + " false";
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
