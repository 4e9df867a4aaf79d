"""HTML of the web pages: report.md's sections rendered (markdown-it), figures put where report.md
shows their PNGs, one page shell with plotly's JavaScript embedded (works offline)."""
from __future__ import annotations

import base64
import copy
import functools
import html
import json
from collections.abc import Callable, Sequence

from markdown_it import MarkdownIt
from markdown_it.token import Token

from optim.reporting._anchor import anchor

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:0;color:#222;line-height:1.45}
nav{position:fixed;top:0;left:0;width:230px;height:100%;overflow:auto;background:#f5f6f8;border-right:1px solid #ddd;
    padding:12px;box-sizing:border-box;font-size:13px}
nav a{display:block;color:#245;text-decoration:none;padding:2px 0}nav a:hover{text-decoration:underline}
main{margin-left:250px;max-width:1100px;padding:8px 24px 60px}
table{border-collapse:collapse;margin:10px 0;font-size:13px}th,td{border:1px solid #ccc;padding:3px 7px;text-align:left}
td{max-width:420px;overflow-wrap:anywhere}th{background:#eef1f5}.same{color:#999}tr:nth-child(even) td{background:#fafafa}code{background:#f1f1f1;padding:0 3px;border-radius:3px}td code{white-space:nowrap}
.figure{margin:14px 0 22px;border:1px solid #e3e3e3;border-radius:4px;padding:4px}
.figure img{max-width:100%}.controls{margin:6px 0;font-size:14px}.controls select{margin:0 12px 0 4px}
.verdict-holds{color:#186a18;font-weight:bold}.verdict-fails{color:#a11;font-weight:bold}
.scroll{max-height:80vh;overflow:auto;border:1px solid #e3e3e3}.scroll table{margin:0;font-size:12px}
.scroll td,.scroll th{min-width:150px}.wide{overflow-x:auto}.wide td,.wide th{min-width:110px}
.note{color:#a60;font-size:13px}
footer{margin-top:40px;font-size:12px;color:#666}
"""


@functools.cache  # pure memo: the installed plotly.js, read once
def _plotly_js() -> str:
    from plotly.offline import get_plotlyjs  # start-up time: plotly.offline (plotly.js, 4.6 MB) loads only when used (python -X importtime)

    return get_plotlyjs()


def figure_html(fig: dict, div_id: str) -> str:
    """A figure (``optim.web._figures``: the dict plotly.js reads) as a div and its script (plotly.js itself is in the
    page's head); plotly.io writes it as it writes a ``plotly.graph_objects.Figure``, without validating it again."""
    import plotly.io as pio  # start-up time: loads only when a page is written
    from _plotly_utils.utils import convert_to_base64

    # the caller's figure stays as it is; a plotly.graph_objects figure (a builder written for one) gives its own,
    # validated dict (tests/optim/web/test_figures.py tells its author to build the dict instead)
    fig = copy.deepcopy(fig) if isinstance(fig, dict) else fig.to_dict()
    convert_to_base64(fig)  # numpy arrays as plotly.js typed arrays, as plotly.graph_objects' to_dict writes them
    return pio.to_html(fig, validate=False, full_html=False, include_plotlyjs=False, div_id=div_id,
                       config={"displaylogo": False, "responsive": True})


def png_html(data: bytes, alt: str) -> str:
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{base64.b64encode(data).decode()}">'


def _md() -> MarkdownIt:
    return MarkdownIt("commonmark", {"html": False}).enable("table")


def render_markdown(text: str, figure: Callable[[str, str], str], ids: set | None = None) -> tuple[str, list, dict]:
    """report.md as HTML: headings get GitHub's anchors; a paragraph that is only an image becomes
    ``figure(src, alt)`` (HTML). Returns (html, sections [(level, id, title)], figure section {src: id})."""
    md = _md()
    tokens = md.parse(text)
    ids = set() if ids is None else ids
    sections, out = [], []
    where: dict[str, str] = {}
    current = ""
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if tok.type == "heading_open":
            title = tokens[i + 1].content.replace("`", "")
            sid = base = anchor(title) or "section"
            k = 1
            while sid in ids:
                sid, k = f"{base}-{k}", k + 1
            ids.add(sid)
            tok.attrSet("id", sid)
            sections.append((int(tok.tag[1]), sid, title))
            current = sid
        inline = tokens[i + 1] if i + 2 < len(tokens) else None
        if (tok.type == "paragraph_open" and inline is not None and inline.type == "inline"
                and inline.children is not None and len(inline.children) == 1 and inline.children[0].type == "image"):
            img = inline.children[0]
            src = str(img.attrGet("src"))  # markdown-it gives every image its src as a string
            where.setdefault(src, current)
            block = Token("html_block", "", 0)
            block.content = figure(src, img.content or "") + "\n"
            out.append(block)
            i += 3
            continue
        if tok.type == "inline" and tok.children:
            tok.children = [_image_as_text(c) for c in tok.children]
        out.append(tok)
        i += 1
    return md.renderer.render(out, md.options, {}), sections, where


def _image_as_text(tok: Token) -> Token:
    """An image inside running text is shown as its alt text: the page loads no file a report names."""
    if tok.type != "image":
        return tok
    text = Token("text", "", 0)
    text.content = f"[image: {tok.content or tok.attrGet('src') or ''}]"
    return text


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """HTML table; cells are HTML already (escape text with ``html.escape``)."""
    head = "".join(f"<th>{h}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def verdict_class(verdict: str) -> str:
    return "verdict-holds" if verdict == "holds" else "verdict-fails" if verdict == "does not hold" else ""


def page(title: str, body: str, sections: Sequence[tuple[int, str, str]], footer: str = "", scripts: str = "") -> str:
    nav = "".join(f'<a href="#{sid}" style="padding-left:{8 * (lvl - 1)}px">{html.escape(t)}</a>'
                  for lvl, sid, t in sections if lvl <= 3)
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{html.escape(title)}</title>"
        f"<style>{CSS}</style>\n<script type=\"text/javascript\">{_plotly_js()}</script>\n</head>\n<body>"
        f"<nav><b>{html.escape(title)}</b>{nav}</nav>\n<main>\n{body}\n<footer>{footer}</footer></main>\n"
        f"{scripts}</body></html>\n"
    )


def json_script(element_id: str, data: object) -> str:

    """Data for the page's scripts, as a JSON script element (never executed)."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}">{text}</script>'
