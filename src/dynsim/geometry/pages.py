"""Self-contained HTML pages: the 3-D viewer page and the comparison report.

Every page carries all it needs (the viewer's JavaScript, the scene, the figures as
data URIs) and so opens from a file with no network and no server. Every piece of user
text (robot and task names, descriptions, reasons) is HTML-escaped.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from functools import cache
from pathlib import Path

import meshcat

#: meshcat's bundled three.js viewer (the file its static HTML export inlines).
VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"

_STYLE = """
body { margin: 0; font-family: system-ui, sans-serif; color: #222; background: #fafafa; }
header { padding: 0.6em 1em; }
header h1 { font-size: 1.3em; margin: 0 0 0.2em 0; }
header p, header li { margin: 0.1em 0; font-size: 0.9em; }
header ul { padding-left: 1.2em; margin: 0.2em 0; }
#meshcat-pane { width: 100%; height: 82vh; overflow: hidden; position: relative; }
details { font-size: 0.9em; max-width: 70em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
main { padding: 0 1em 2em 1em; }
img { max-width: 100%; }
"""


@cache
def viewer_javascript() -> str:
    """The text of meshcat's viewer bundle."""
    return VIEWER_JS.read_text(encoding="utf-8")


def viewer_page(title: str, description: str, facts: Sequence[str],
                commands: Sequence[bytes]) -> str:
    """A page with a heading and meshcat's viewer replaying ``commands`` (msgpack bytes).

    Args:
        title: page title and heading (escaped).
        description: a paragraph under the heading (escaped).
        facts: short lines listed under it (escaped).
        commands: meshcat drawing commands, each ``umsgpack.packb(command.lower())``.
    """
    encoded = json.dumps([base64.b64encode(c).decode("ascii") for c in commands])
    items = "".join(f"<li>{html.escape(f)}</li>" for f in facts)
    text = (f"<details><summary>task description</summary>{html.escape(description)}</details>"
            if description else "")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{_STYLE}</style></head>
<body>
<header><h1>{html.escape(title)}</h1><ul>{items}</ul>{text}</header>
<div id="meshcat-pane"></div>
<script>{viewer_javascript()}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
for (const command of {encoded}) {{
  const text = atob(command);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
</script>
</body></html>
"""


def report_page(title: str, paragraphs: Sequence[str], head: Sequence[str],
                rows: Sequence[Sequence[object]], figures: Sequence[tuple[str, bytes]],
                links: Sequence[tuple[str, str]], notes: Sequence[str] = (),
                legend: Sequence[str] = ()) -> str:
    """A report: paragraphs, a table, links (to the animations) and embedded PNG figures.

    Args:
        title: heading (escaped).
        paragraphs: text paragraphs (escaped).
        head: the table's header cells (escaped).
        rows: the table's rows (cells shown with ``str``, escaped).
        figures: (caption, PNG bytes) per figure, embedded as data URIs.
        links: (label, relative href) per link.
        notes: lines listed after the table (escaped).
        legend: what the table's columns mean, one line each, folded under the table
            (escaped).
    """
    def cells(values, tag):
        return "".join(f"<{tag}>{html.escape(str(v))}</{tag}>" for v in values)

    table = (f"<table><thead><tr>{cells(head, 'th')}</tr></thead><tbody>"
             + "".join(f"<tr>{cells(r, 'td')}</tr>" for r in rows) + "</tbody></table>")
    parts = [f"<p>{html.escape(p)}</p>" for p in paragraphs] + [table]
    if legend:
        parts.append("<details><summary>What the columns mean</summary><ul>" + "".join(
            f"<li>{html.escape(x)}</li>" for x in legend) + "</ul></details>")
    if notes:
        parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    if links:
        parts.append("<h2>3-D views</h2><ul>" + "".join(
            f'<li><a href="{html.escape(href, quote=True)}">{html.escape(label)}</a></li>'
            for label, href in links) + "</ul>")
    for caption, png in figures:
        data = base64.b64encode(png).decode("ascii")
        parts.append(f'<figure><img alt="{html.escape(caption, quote=True)}" '
                     f'src="data:image/png;base64,{data}"><figcaption>'
                     f"{html.escape(caption)}</figcaption></figure>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{_STYLE}</style></head>
<body><header><h1>{html.escape(title)}</h1></header>
<main>{''.join(parts)}</main></body></html>
"""
