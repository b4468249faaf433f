"""The sessions index (``/sessions``) and folder pages (``/files/<session>/``) of ``--out``.

Every folder of ``--out`` is one participant's (or, before an ID was entered, one server
start's: ``console-<date>-<time>``); every ``<activity>-<n>.mcap`` in it is one run, and the
folder ``<activity>-<n>/`` beside it holds what the run made: the results page, figures,
CSV tables, the calibration's attempts. The index lists each run with links to those, newest
participant first; a folder page lists a folder's files. Pages are plain HTML with no script
(the server's content security policy), readable without the console open.
"""

from __future__ import annotations

import datetime as dt
import html
import re
from pathlib import Path

RUN = re.compile(r"^(?P<activity>[a-z_]+)-(?P<n>\d+)\.mcap$")
KINDS = {  # suffix -> how a run's file is listed
    ".html": "pages",
    ".png": "figures",
    ".svg": "figures",
    ".csv": "tables (CSV)",
    ".json": "data (JSON)",
    ".mcap": "recordings",
}
MAX_FILES_PER_KIND = 40
ACTIVITY_NAMES = {
    "free": "free teleoperation",
    "calibration": "calibration",
    "targeting": "targeting study",
    "gripper": "gripper mode",
}
STYLE = (
    "body{font-family:system-ui,sans-serif;margin:0;color:#111;background:#fff}"
    "main{max-width:70rem;margin:0 auto;padding:1rem 1.5rem}"
    "table{border-collapse:collapse;width:100%}th,td{border-bottom:1px solid #bbb;"
    "padding:.4rem .5rem;text-align:left;vertical-align:top}a{color:#0645ad}"
    "ul{margin:.2rem 0;padding-left:1.2rem}.small{font-size:.9rem;color:#333}"
)


def _page(title: str, body: str) -> str:
    return (
        f'<!doctype html><html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>"
        f"<body><main><h1>{html.escape(title)}</h1>{body}</main></body></html>"
    )


def _link(href: str, text: str) -> str:
    return f'<a href="{html.escape(href, quote=True)}">{html.escape(text)}</a>'


def _when(path: Path) -> str:
    stamp = dt.datetime.fromtimestamp(path.stat().st_mtime)
    return stamp.strftime("%Y-%m-%d %H:%M")


def _run_files(out_dir: Path, folder: Path) -> str:
    """What a run made, grouped by kind, as lists of links."""
    if not folder.is_dir():
        return '<span class="small">nothing besides the log</span>'
    groups: dict[str, list[Path]] = {}
    for path in sorted(folder.rglob("*")):
        kind = KINDS.get(path.suffix)
        if kind is not None and path.is_file():
            groups.setdefault(kind, []).append(path)
    parts = []
    for kind in dict.fromkeys(KINDS.values()):
        files = groups.get(kind, [])
        if not files:
            continue
        items = "".join(
            f"<li>{_link(_url(out_dir, p), p.relative_to(folder).as_posix())}</li>"
            for p in files[:MAX_FILES_PER_KIND]
        )
        more = len(files) - MAX_FILES_PER_KIND
        if more > 0:
            items += f"<li>{_link(_url(out_dir, folder) + '/', f'and {more} more')}</li>"
        parts.append(f"<p><strong>{html.escape(kind)}</strong></p><ul>{items}</ul>")
    return "".join(parts) or '<span class="small">nothing besides the log</span>'


def _url(out_dir: Path, path: Path) -> str:
    return "/files/" + path.relative_to(out_dir).as_posix()


def runs_of(folder: Path) -> list[tuple[str, int, Path]]:
    """(activity, n, log) of each run in a participant's folder, in the order they ran."""
    runs = []
    for path in folder.glob("*.mcap"):
        match = RUN.match(path.name)
        if match:
            runs.append((match["activity"], int(match["n"]), path))
    return sorted(runs, key=lambda r: r[2].stat().st_mtime)


def sessions_page(out_dir: Path) -> str:
    """The index of every run of every participant under ``out_dir``."""
    out_dir = Path(out_dir)
    folders = [p for p in out_dir.iterdir() if p.is_dir()] if out_dir.is_dir() else []
    folders.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    sections = []
    for folder in folders:
        runs = runs_of(folder)
        if not runs:
            continue
        rows = "".join(
            f"<tr><td>{html.escape(ACTIVITY_NAMES.get(a, a))} {n}</td><td>{_when(log)}</td>"
            f"<td>{_link(_url(out_dir, log), log.name)}</td>"
            f"<td>{_run_files(out_dir, log.with_suffix(''))}</td></tr>"
            for a, n, log in runs
        )
        name = html.escape(folder.name)
        sections.append(
            f"<section aria-labelledby='p-{name}'><h2 id='p-{name}'>{name}</h2>"
            f"<p class='small'>{_link(_url(out_dir, folder) + '/', 'all files of ' + name)}</p>"
            f"<table><caption class='small'>runs of {name}, in the order they ran</caption>"
            f"<thead><tr><th scope='col'>run</th><th scope='col'>ended</th>"
            f"<th scope='col'>session log</th><th scope='col'>results, figures and tables</th>"
            f"</tr></thead><tbody>{rows}</tbody></table></section>"
        )
    body = "".join(sections) or "<p>No runs yet. Runs appear here as soon as they start.</p>"
    intro = (
        f"<p>{_link('/', 'Back to the console')}. Every run of every participant in "
        f"<code>{html.escape(str(out_dir))}</code>; a participant's folder is named by the ID "
        "entered in the console.</p>"
    )
    return _page("Sessions", intro + body)


def _entry(out_dir: Path, path: Path) -> str:
    if path.is_dir():
        return f"<li>{_link(_url(out_dir, path) + '/', path.name + '/')}</li>"
    size = f' <span class="small">({path.stat().st_size:,} bytes)</span>'
    return f"<li>{_link(_url(out_dir, path), path.name)}{size}</li>"


def folder_page(out_dir: Path, folder: Path) -> str:
    """A folder of ``out_dir``: its subfolders and files, as links."""
    rel = folder.relative_to(out_dir).as_posix()
    inside = [p for p in folder.iterdir() if p.resolve().is_relative_to(out_dir)]  # no escapes
    entries = sorted(inside, key=lambda p: (not p.is_dir(), p.name))
    items = "".join(_entry(out_dir, p) for p in entries)
    up = _link("/sessions", "all sessions")
    body = f"<p>{up}</p><ul>{items}</ul>" if items else f"<p>{up}</p><p>This folder is empty.</p>"
    return _page(f"Files of {rel}", body)


__all__ = ["folder_page", "runs_of", "sessions_page"]
