"""Building self-contained HTML5 pages: elements whose text is always escaped, a page with its style sheet.

:func:`el` is the only way markup is made: every ``str`` (or number) given to
it, as a child or an attribute value, is escaped (:func:`html.escape`); only
what :func:`el` itself returned (:class:`Markup`) is taken as markup. A page
needs nothing from the network: its style sheet is inline and its pictures
are ``data:`` URIs (:func:`png_data_uri`).
"""
from __future__ import annotations

import base64
import html
import math
import os
from collections.abc import Iterable
from pathlib import Path
from urllib.parse import quote

#: HTML5's void elements: no content, no end tag.
VOID = frozenset({"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"})

#: Verdict classes of :func:`banner` and of table cells: their colours are in :data:`STYLE`.
PASS, FAIL, WARN, INFO = "pass", "fail", "warn", "info"


class Markup(str):
    """Text that is HTML already (made by :func:`el`, :func:`join` or :func:`page`): not escaped again."""


def _children(items) -> Iterable[str]:
    for c in items:
        if c is None or c is False:
            continue
        if isinstance(c, Markup):
            yield c
        elif isinstance(c, (list, tuple)):
            yield from _children(c)
        else:
            yield html.escape(str(c), quote=False)


def _attributes(attrs: dict) -> str:
    out = []
    for key, value in attrs.items():
        name = key.rstrip("_").replace("_", "-")   # class_ -> class, data_x -> data-x
        if value is None or value is False:
            continue
        out.append(f" {name}" if value is True else f' {name}="{html.escape(str(value), quote=True)}"')
    return "".join(out)


def el(tag: str, *children: object, **attrs: object) -> Markup:
    """``<tag attrs>children</tag>`` with every text child and attribute value escaped.

    Children: :class:`Markup` as it is, ``None``/``False`` left out, lists
    flattened, anything else as escaped text. Attributes: a trailing ``_`` is
    dropped and ``_`` becomes ``-`` (``class_``, ``data_state``); ``True`` is a
    bare attribute, ``None``/``False`` none.
    """
    head = f"<{tag}{_attributes(attrs)}>"
    if tag in VOID:
        if children:
            raise ValueError(f"<{tag}> is a void element: it takes no children")
        return Markup(head)
    return Markup(head + "".join(_children(children)) + f"</{tag}>")


def join(*parts: object) -> Markup:
    """Several children as one piece of markup (text parts escaped)."""
    return Markup("".join(_children(parts)))


def number(x: object, digits: int = 4) -> str:
    """A number for a table: ``digits`` significant digits, integers whole, ``inf`` and ``nan`` named, None "-"."""
    if x is None or x == "":
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{digits}g}"


def png_data_uri(path: str | Path) -> str:
    """The PNG file ``path`` as a ``data:image/png;base64,...`` URI."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def relative_url(path: str | Path, base: str | Path) -> str:
    """A relative URL from a page in directory ``base`` to the file ``path`` (each part percent-encoded)."""
    rel = os.path.relpath(Path(path).resolve(), Path(base).resolve())
    return "/".join(quote(part) for part in Path(rel).parts)


def table(head: list, rows: list, class_: str | None = None, numeric: Iterable[int] = ()) -> Markup:
    """A table: ``head`` cells, then ``rows``; a row is a list of cells, ``(cells, row_class)``, or a
    ``<tr>`` made with :func:`el` (a cell across columns); the columns ``numeric`` are right-aligned."""
    numeric = set(numeric)

    def cells(tag, values):
        return [el(tag, v, class_="num" if j in numeric else None) for j, v in enumerate(values)]

    body = []
    for r in rows:
        if isinstance(r, Markup):
            body.append(r)
            continue
        values, row_class = r if isinstance(r, tuple) else (r, None)
        body.append(el("tr", cells("td", values), class_=row_class))
    return el("div", el("table", el("thead", el("tr", cells("th", head))), el("tbody", body), class_=class_),
              class_="scroll")


def definitions(items: Iterable[tuple]) -> Markup:
    """A ``<dl>`` of ``(term, description)`` pairs (a None description: the pair is left out)."""
    return el("dl", [(el("dt", k), el("dd", v)) for k, v in items if v is not None])


def banner(kind: str, headline: object, *lines: object) -> Markup:
    """The verdict at the top of a page: ``kind`` (:data:`PASS`, :data:`FAIL`, :data:`WARN`, :data:`INFO`)
    colours it."""
    return el("section", el("p", headline, class_="headline"), [el("p", line) for line in lines if line],
              class_=f"banner {kind}", id="verdict", data_verdict=kind)


def page(title: str, body: object, lang: str = "en") -> str:
    """A whole HTML5 document: ``title``, the style sheet, ``body`` (markup)."""
    head = el("head", el("meta", charset="utf-8"),
              el("meta", name="viewport", content="width=device-width, initial-scale=1"),
              el("title", title), el("style", Markup(STYLE)))
    return "<!DOCTYPE html>\n" + el("html", head, el("body", el("main", body)), lang=lang) + "\n"


STYLE = """
:root { --pass: #1a7f37; --fail: #cf222e; --warn: #9a6700; --info: #57606a; --line: #d0d7de; --soft: #f6f8fa; }
body { margin: 0; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: #1f2328; background: #fff; }
main { max-width: 1100px; margin: 0 auto; padding: 1.2em 1.5em 3em; }
h1 { font-size: 1.55em; margin: 0.2em 0 0.1em; }
h2 { font-size: 1.2em; margin: 1.8em 0 0.6em; padding-bottom: 0.2em; border-bottom: 1px solid var(--line); }
h3 { font-size: 1em; margin: 1.2em 0 0.4em; }
p.lead { color: var(--info); margin: 0 0 1em; }
nav { font-size: 0.9em; margin: 0.6em 0 0; color: var(--info); }
nav a { margin-right: 1.2em; }
a { color: #0969da; }
code, .mono, td.mono { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.88em; }
.banner { border-radius: 8px; padding: 0.8em 1.1em; margin: 0.8em 0 0.4em; color: #fff; }
.banner p { margin: 0.15em 0; }
.banner .headline { font-size: 1.35em; font-weight: 700; }
.banner.pass { background: var(--pass); }
.banner.fail { background: var(--fail); }
.banner.warn { background: var(--warn); }
.banner.info { background: var(--info); }
div.scroll { overflow-x: auto; }
table { border-collapse: collapse; width: 100%; margin: 0.4em 0 1em; font-size: 0.92em; }
th, td { border-bottom: 1px solid var(--line); padding: 0.35em 0.6em; text-align: left; vertical-align: top; }
thead th { background: var(--soft); border-bottom: 2px solid var(--line); white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.fail td { background: #ffebe9; }
tr.warn td { background: #fff8c5; }
.verdict { display: inline-block; min-width: 3.2em; text-align: center; border-radius: 1em; padding: 0 0.6em;
           font-weight: 600; color: #fff; }
.verdict.pass { background: var(--pass); }
.verdict.fail { background: var(--fail); }
.verdict.warn { background: var(--warn); }
.verdict.info { background: var(--info); }
.fail-value { color: var(--fail); font-weight: 600; }
td.detail { color: var(--fail); font-size: 0.9em; }
.use { display: inline-block; width: 6em; height: 0.6em; background: var(--soft); border: 1px solid var(--line);
       border-radius: 3px; vertical-align: middle; margin-left: 0.4em; overflow: hidden; }
.use > span { display: block; height: 100%; background: var(--pass); }
.use.fail > span { background: var(--fail); }
table.wide td, table.wide th { padding: 0.25em 0.45em; }
table.variants thead th { white-space: normal; overflow-wrap: anywhere; }
table.fmus code { font-size: 0.8em; word-break: break-all; }
td.wrap { word-break: break-all; }
figure { margin: 1em 0 1.6em; }
figure img, figure video { display: block; max-width: 100%; height: auto; border: 1px solid var(--line);
                           border-radius: 4px; }
figcaption { color: var(--info); font-size: 0.9em; margin-top: 0.3em; }
dl { display: grid; grid-template-columns: max-content 1fr; gap: 0.25em 1.2em; margin: 0.4em 0 1em; }
dt { font-weight: 600; }
dd { margin: 0; word-break: break-word; }
.note { color: var(--info); font-size: 0.9em; }
@media print { .banner, .verdict { -webkit-print-color-adjust: exact; print-color-adjust: exact; } }
"""

__all__ = ["Markup", "el", "join", "number", "png_data_uri", "relative_url", "table", "definitions", "banner",
           "page", "PASS", "FAIL", "WARN", "INFO", "VOID", "STYLE"]
