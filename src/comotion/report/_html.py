"""The HTML report: contents, a summary table, one section per experiment with its run, figures,
rendered media (images and videos), checks and params.

Each ``<out_dir>/<id>/metrics.json`` may carry ``"run"`` (``started`` ISO-8601 UTC, ``version``,
``seed``, ``quick``) and ``"media"`` (``[{"name", "file", "kind"}]``, files beside the figures);
files written before those fields existed are shown without them. A section whose run is older
than the current one (the experiments just run, or else the newest run in the folder) is marked
"from an earlier run".
"""

from __future__ import annotations

import datetime
import html
import json
import os
import re
import urllib.parse
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any

from .. import __version__
from .._errors import FileFormatError, InvalidInputError
from .._fileio import atomic_write_text

__all__ = ["MetricsFolder", "earlier_runs", "load_metrics", "read_metrics", "summary_markdown",
           "write_report"]

# Experiments started this close after the previous one ended belong to the same batch run (s):
# the runner saves figures, media and metrics between two experiments.
_BATCH_GAP_S = 60.0
_VIDEO_TYPES = {".webm": "video/webm", ".mp4": "video/mp4"}
_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")

_STYLE = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{margin-bottom:.2em} h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}
td,th{border:1px solid #ddd;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f4f4f4} .ok{color:#176c2a;font-weight:600} .no{color:#b00020;font-weight:600}
.err{background:#fde8e8;padding:.6em;white-space:pre-wrap;font-family:monospace;font-size:.85em}
img,video{max-width:100%;border:1px solid #eee;margin:.4em 0} .muted{color:#666;font-size:.9em}
details{margin:.4em 0} code{background:#f4f4f4;padding:0 .2em}
.stale{background:#fff4d6;border-left:4px solid #c98a00;padding:.3em .6em;font-weight:600}
section.earlier h2{color:#7a5a00} nav ol{columns:2} .top{font-size:.85em;margin-left:.6em}
"""


@dataclass(frozen=True)
class MetricsFolder:
    """The metrics files of a report folder, the readable and the malformed ones.

    Attributes
    ----------
    records : tuple of dict
        The well-formed ``<id>/metrics.json`` objects, in the experiments' order.
    malformed : tuple of str
        One line per file that could not be read or is malformed, naming the file and why.
    """

    records: tuple[dict[str, Any], ...]
    malformed: tuple[str, ...]


def read_metrics(out_dir: str | os.PathLike[str]) -> MetricsFolder:
    """Every ``<out_dir>/<id>/metrics.json``, the malformed ones set aside with their reason."""
    from ..experiments import sort_key

    records, malformed = [], []
    for path in sorted(Path(out_dir).glob("*/metrics.json")):
        try:
            records.append(_read_record(path))
        except FileFormatError as error:
            malformed.append(str(error))
    records.sort(key=lambda m: sort_key(m["id"]))
    return MetricsFolder(tuple(records), tuple(malformed))


def load_metrics(out_dir: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """All ``<out_dir>/<id>/metrics.json`` files, in the experiments' order.

    Raises
    ------
    FileFormatError
        For the first file that cannot be read or is malformed (:func:`read_metrics` instead
        sets such files aside).
    """
    folder = read_metrics(out_dir)
    if folder.malformed:
        raise FileFormatError(folder.malformed[0])
    return list(folder.records)


def _read_record(path: Path) -> dict[str, Any]:
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        reason = " ".join(str(error).split()) or type(error).__name__
        raise FileFormatError(f"cannot read metrics file {path}: {reason}") from None
    _check_record(path, record)
    return record


# Optional fields of a metrics file and the JSON type the report needs them to have.
_FIELD_TYPES: dict[str, tuple[type, ...]] = {
    "title": (str,), "source": (str,), "notes": (str,), "error": (str,),
    "measured": (dict,), "params": (dict,), "checks": (list,), "figures": (list,),
    "elapsed_s": (int, float),
}


_CHECK_KEYS = {"name", "reported", "measured", "holds"}


def _check_record(path: Path, record: Any) -> None:
    if not isinstance(record, dict) or not isinstance(record.get("id"), str):
        raise FileFormatError(f"metrics file {path} must hold an object with a string 'id'")
    for field, types in _FIELD_TYPES.items():
        value = record.get(field, types[0]())
        if isinstance(value, bool) or not isinstance(value, types):
            raise FileFormatError(f"metrics file {path}: {field!r} must be a JSON "
                                  f"{'number' if types[0] is int else types[0].__name__}, "
                                  f"got {type(value).__name__}")
    if not all(isinstance(c, dict) and isinstance(c.get("name"), str)
               and isinstance(c.get("criterion", ""), str) and c.keys() >= _CHECK_KEYS
               for c in record.get("checks", [])):
        raise FileFormatError(f"metrics file {path}: 'checks' must be a list of objects with a "
                              f"string 'name', 'reported', 'measured' and 'holds'")
    if not all(isinstance(f, str) and PurePath(f).name == f for f in record.get("figures", [])):
        raise FileFormatError(f"metrics file {path}: 'figures' must be a list of plain file "
                              f"names")
    media = record.get("media", [])
    if not isinstance(media, list) or not all(
            isinstance(m, dict) and isinstance(m.get("file"), str)
            and PurePath(m["file"]).name == m["file"] for m in media):
        raise FileFormatError(f"metrics file {path}: 'media' must be a list of objects whose "
                              f"'file' is a plain file name")
    run = record.get("run")
    if run is not None and (not isinstance(run, dict) or _started(record) is None):
        raise FileFormatError(f"metrics file {path}: 'run' must be an object whose 'started' is "
                              f"an ISO-8601 time")


def _started(metrics: dict[str, Any]) -> datetime.datetime | None:
    """When the experiment's run started (UTC), None for files written without ``"run"``."""
    run = metrics.get("run")
    if not isinstance(run, dict) or not isinstance(run.get("started"), str):
        return None
    try:
        moment = datetime.datetime.fromisoformat(run["started"])
    except ValueError:
        return None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=datetime.UTC)
    return moment.astimezone(datetime.UTC)


def earlier_runs(records: list[dict[str, Any]],
                 current: Iterable[str] | None = None) -> set[str]:
    """Ids of the records that come from a run older than the current one.

    ``current`` names the experiments just run (everything else is earlier). Without it the
    current run is the newest batch in the folder: the newest record and those that started
    within a minute of the end of the one before, as a batch run chains them. Records without
    a ``"run"`` start time are earlier than any record with one; when none has one, none is.
    """
    ids = [str(m["id"]) for m in records]
    if current is not None:
        if isinstance(current, str):
            raise InvalidInputError("current must be a collection of experiment ids, not a str")
        now = {str(i) for i in current}
        return {i for i in ids if i not in now}
    timed = sorted(((moment, m) for m in records if (moment := _started(m)) is not None),
                   key=lambda pair: pair[0])
    if not timed:
        return set()
    batch = {str(timed[-1][1]["id"])}
    batch_start = timed[-1][0]
    for moment, metrics in reversed(timed[:-1]):
        ended = moment + datetime.timedelta(seconds=float(metrics.get("elapsed_s", 0.0)))
        if (batch_start - ended).total_seconds() > _BATCH_GAP_S:
            break
        batch.add(str(metrics["id"]))
        batch_start = moment
    return {i for i in ids if i not in batch}


def _anchor(experiment_id: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", experiment_id)


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        text = f"{value:.6g}"
    elif isinstance(value, (dict, list)):
        text = json.dumps(value)
        if len(text) > 160:
            text = text[:157] + "..."
    else:
        text = str(value)
    return html.escape(text)


def _verdict(holds: bool) -> str:
    return '<span class="ok">holds</span>' if holds else '<span class="no">does not hold</span>'


def _verdict_word(metrics: dict[str, Any]) -> str:
    from ..experiments import verdict

    return verdict(metrics)


def _table(rows: list[list[str]], header: list[str], *, table_id: str = "") -> str:
    head = "".join(f"<th>{h}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    attribute = f' id="{table_id}"' if table_id else ""
    return f"<table{attribute}><tr>{head}</tr>{body}</table>"


def _src(experiment_id: str, file: str) -> str:
    return html.escape(urllib.parse.quote(f"{experiment_id}/{file}"))


def _date(moment: datetime.datetime | None) -> str:
    return "date unknown" if moment is None else moment.strftime("%Y-%m-%d %H:%M:%S UTC")


def _versions_text(run: dict[str, Any]) -> str:
    """"; python 3.11.7, mujoco 4.2.0, …" from a run's ``versions``, empty without them."""
    found = run.get("versions")
    if not isinstance(found, dict):
        return ""
    return "; " + html.escape(", ".join(f"{name} {value}" for name, value in found.items()
                                        if name != "comotion"))


def _environments_line(records: list[dict[str, Any]]) -> str:
    """The report header's line naming the library versions the runs were made with."""
    seen = []
    for m in records:
        run = m.get("run") if isinstance(m.get("run"), dict) else {}
        text = _versions_text(run).removeprefix("; ")
        if text and text not in seen:
            seen.append(text)
    if not seen:
        return ""
    if len(seen) == 1:
        return f'<p class="muted" id="versions">made with {seen[0]}</p>'
    return ('<p class="stale" id="versions">the sections were made with different versions: '
            + " | ".join(seen) + "</p>")


def _run_line(metrics: dict[str, Any], earlier: bool) -> str:
    run = metrics.get("run") if isinstance(metrics.get("run"), dict) else {}
    moment = _started(metrics)
    version = run.get("version", metrics.get("comotion_version", "unknown"))
    seed = run.get("seed", metrics.get("seed"))
    quick = run.get("quick", metrics.get("quick"))
    variant = "quick variant" if quick else "full variant"
    line = (f'<p class="muted run">run {html.escape(_date(moment))}; comotion '
            f'{html.escape(str(version))}; seed {html.escape(str(seed))}; {variant}; source: '
            f'{html.escape(str(metrics.get("source", "")))}; '
            f'{float(metrics.get("elapsed_s", 0.0)):.2f} s{_versions_text(run)}</p>')
    if earlier:
        line = (f'<p class="stale">from an earlier run: {html.escape(_date(moment))}</p>'
                + line)
    return line


def _media_html(metrics: dict[str, Any]) -> list[str]:
    """``<img>`` and ``<video>`` elements of the section's media; the encodings of one video
    (same stem, e.g. ``.webm`` and ``.mp4``) become the sources of one element, and an image of
    that stem (or the entry's ``poster``) its poster frame."""
    experiment_id = str(metrics["id"])
    entries = metrics.get("media", [])
    images = {PurePath(e["file"]).stem: e["file"] for e in entries
              if PurePath(e["file"]).suffix.lower() in _IMAGE_SUFFIXES}
    videos: dict[str, list[dict[str, Any]]] = {}
    parts = []
    for entry in entries:
        file = entry["file"]
        suffix = PurePath(file).suffix.lower()
        kind = entry.get("kind") or ("video" if suffix in _VIDEO_TYPES else "image")
        if kind == "video":
            videos.setdefault(PurePath(file).stem, []).append(entry)
        else:
            parts.append(f'<img src="{_src(experiment_id, file)}" '
                         f'alt="{html.escape(str(entry.get("name", file)))}">')
    for stem, sources in videos.items():
        sources.sort(key=lambda e: PurePath(e["file"]).suffix.lower() != ".webm")  # VP9 first
        poster = next((e["poster"] for e in sources if isinstance(e.get("poster"), str)),
                      images.get(stem))
        poster_attribute = f' poster="{_src(experiment_id, poster)}"' if poster else ""
        tags = "".join(
            f'<source src="{_src(experiment_id, e["file"])}" type="'
            f'{_VIDEO_TYPES.get(PurePath(e["file"]).suffix.lower(), "video/mp4")}">'
            for e in sources)
        parts.append(f'<video controls muted preload="metadata" title="{html.escape(stem)}"'
                     f'{poster_attribute}>{tags}video {html.escape(stem)}: this browser plays '
                     f"neither encoding</video>")
    return parts


def _section(metrics: dict[str, Any], earlier: bool) -> str:
    experiment_id = str(metrics["id"])
    title = html.escape(metrics.get("title", ""))
    css = "experiment earlier" if earlier else "experiment"
    parts = [f'<section id="{_anchor(experiment_id)}" class="{css}">',
             f'<h2>{html.escape(experiment_id)} — {title}'
             f'<a class="top" href="#contents">contents</a></h2>',
             _run_line(metrics, earlier)]
    if "error" in metrics:
        parts.append(f'<div class="err">{html.escape(metrics["error"])}</div>')
    if metrics.get("notes"):
        parts.append(f"<p>{html.escape(metrics['notes'])}</p>")
    for figure in metrics.get("figures", []):
        parts.append(f'<img src="{_src(experiment_id, figure)}" alt="{html.escape(figure)}">')
    parts.extend(_media_html(metrics))
    checks = metrics.get("checks", [])
    if checks:
        rows = [
            [html.escape(c["name"]), _fmt(c["reported"]), _fmt(c["measured"]),
             html.escape(c.get("criterion", "")), _verdict(c["holds"])]
            for c in checks
        ]
        parts.append(_table(rows, ["check", "reported", "measured", "criterion", "verdict"]))
    measured = metrics.get("measured", {})
    if measured:
        rows = [[html.escape(k), _fmt(v)] for k, v in measured.items()]
        parts.append("<details><summary>all measured values</summary>"
                     + _table(rows, ["name", "value"]) + "</details>")
    params = metrics.get("params", {})
    if params:
        rows = [[html.escape(k), _fmt(v)] for k, v in params.items()]
        parts.append("<details><summary>params used</summary>"
                     + _table(rows, ["param", "value"]) + "</details>")
    parts.append("</section>")
    return "\n".join(parts)


def _gl_line() -> str:
    from ..render import NO_GL_MESSAGE, gl_available

    if gl_available():
        return ""
    return f'<p class="stale" id="no-gl">{html.escape(NO_GL_MESSAGE)}; the physics sections have' \
           " no rendered pictures.</p>"


def write_report(out_dir: str | os.PathLike[str], *,
                 current: Iterable[str] | None = None, skip_malformed: bool = False) -> Path:
    """Write ``<out_dir>/report.html`` (and ``summary.md``) from every metrics file there.

    Parameters
    ----------
    out_dir : path
        The folder of ``<id>/metrics.json`` files.
    current : iterable of str, optional
        Ids of the experiments the current run made; sections of other ids are marked as from
        an earlier run. Default: the newest batch in the folder (see :func:`earlier_runs`).
    skip_malformed : bool
        Leave out metrics files that cannot be read or are malformed, each flagged by one line
        at the top of the report (see :func:`read_metrics`), instead of raising.

    Returns
    -------
    Path
        The report's path.
    """
    folder = read_metrics(out_dir)
    if folder.malformed and not skip_malformed:
        raise FileFormatError(folder.malformed[0])
    records = list(folder.records)
    earlier = earlier_runs(records, current)
    summary_rows, contents = [], []
    for m in records:
        experiment_id = str(m["id"])
        checks = m.get("checks", [])
        passed = sum(1 for c in checks if c.get("holds"))
        css = "ok" if m.get("holds") else "no"
        link = f'<a href="#{_anchor(experiment_id)}">{html.escape(experiment_id)}</a>'
        run = _date(_started(m)) + (" (earlier run)" if experiment_id in earlier else "")
        summary_rows.append([
            link, html.escape(m.get("title", "")),
            f'<span class="{css}">{_verdict_word(m)}</span>',
            f"{passed}/{len(checks)}",
            "quick" if m.get("quick") else "full",
            html.escape(run),
        ])
        marker = ' <span class="muted">(from an earlier run)</span>' \
            if experiment_id in earlier else ""
        contents.append(f"<li>{link} — {html.escape(m.get('title', ''))}{marker}</li>")
    total = len(records)
    holding = sum(1 for m in records if m.get("holds"))
    page = (
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>comotion reproduction report</title><style>{_STYLE}</style></head><body>"
        "<h1>comotion — reproduction report</h1>"
        f'<p class="muted">comotion {__version__}; {holding} of {total} experiments reproduce'
        " the papers' reported results. Every measured value was computed by the run named in"
        " its section; the reported column restates the paper.</p>"
        + _environments_line(records)
        + _gl_line()
        + "".join(f'<p class="stale malformed">skipped: {html.escape(line)}</p>'
                  for line in folder.malformed)
        + f'<nav id="contents"><h2>Contents</h2><ol>{"".join(contents)}</ol></nav>'
        + _table(summary_rows, ["id", "title", "verdict", "checks", "variant", "run"],
                 table_id="summary")
        + "".join(_section(m, str(m["id"]) in earlier) for m in records)
        + "</body></html>"
    )
    atomic_write_text(Path(out_dir) / "summary.md", summary_markdown(records))
    return atomic_write_text(Path(out_dir) / "report.html", page)


def summary_markdown(records: list[dict[str, Any]]) -> str:
    """A Markdown table of every experiment's verdict and checks (for REPRODUCTION.md)."""
    lines = ["| id | title | verdict | checks | variant |", "|---|---|---|---|---|"]
    for m in records:
        checks = m.get("checks", [])
        passed = sum(1 for c in checks if c.get("holds"))
        lines.append(f"| {m['id']} | {m.get('title', '')} | {_verdict_word(m)} | "
                     f"{passed}/{len(checks)} | {'quick' if m.get('quick') else 'full'} |")
    lines.append("")
    for m in records:
        failing = [c for c in m.get("checks", []) if not c.get("holds")]
        if failing or "error" in m or m.get("notes"):
            lines.append(f"- **{m['id']}**: " + "; ".join(
                [f"`{c['name']}` measured {_plain(c['measured'])} vs {_plain(c['reported'])}"
                 for c in failing]
                + ([m["error"]] if "error" in m else [])
                + ([m["notes"]] if m.get("notes") else [])))
    return "\n".join(lines) + "\n"


def _plain(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)
