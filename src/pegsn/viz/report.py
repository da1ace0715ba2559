"""A short Markdown report of one run, beside its summary, with the pictures embedded."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import quote

from pegsn.config import Config


def _value(value) -> str:
    if isinstance(value, float):
        return f"{value:.3f}"
    if isinstance(value, list):
        return ", ".join(_value(v) for v in value) or "none"
    return "n/a" if value is None else str(value)


#: Characters that open Markdown's inline markup, or end a table cell, where user strings stand (mid-line).
_MARKDOWN = set("\\`*_{}[]()#!|~$")
_HTML = {"<": "&lt;", ">": "&gt;", "&": "&amp;", '"': "&quot;"}


def markdown(text: object) -> str:
    """``text`` shown literally in Markdown: punctuation backslash-escaped, HTML's characters as entities."""
    return "".join(_HTML.get(c, f"\\{c}" if c in _MARKDOWN else c) for c in str(text)).replace("\n", " ")


def _code(text: str) -> str:
    """``text`` as a code span (shown literally, HTML included), or escaped if it holds a backtick."""
    return f"`{text}`" if "`" not in text and "\n" not in text else markdown(text)


def write_report(summary: dict, config: Config, folder: Path, files: list[str]) -> Path:
    """Write ``report.md`` in ``folder``: the metrics table, the layers used, and ``files`` linked."""
    layers = {name: getattr(config, name).method for name in ("tracking", "assignment", "planning", "following",
                                                              "control")}
    lines = [
        f"# pegsn run, seed {config.sim.seed}",
        "",
        f"{summary['captured']} of {summary['evaders']} evaders captured"
        + (f", the last at t = {summary['time_to_capture_all']:.1f} s." if summary["time_to_capture_all"] else "."),
        "",
        "Layers: " + ", ".join(f"{name} {_code(method)}" for name, method in layers.items())
        + f"; configuration hash `{config.digest()}` (`config.toml`).",
        "",
        "| metric | value |",
        "|---|---|",
        *[f"| {key} | {_value(value)} |" for key, value in summary.items()],
        "",
    ]
    for name in files:
        link = quote(name)
        if name.endswith((".png", ".gif")):
            lines += [f"![{markdown(name)}]({link})", ""]
        else:
            lines += [f"- [{markdown(name)}]({link})"]
    path = folder / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
