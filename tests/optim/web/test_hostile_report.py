"""A report is safe to share: a hostile study's text runs no script in a browser, loads no file, and puts no
local byte into report.html - also when report.md itself is tampered with and the page rebuilt.

Truth: what headless Chromium does with the page (a flag the attacks would set, every request it makes)
and the bytes of a unique local file, looked for in the page and in every data URI it embeds.
"""
import base64
import re
import shutil
import uuid
from pathlib import Path

import pytest
import yaml

from optim.cli import run_main
from optim.web.report import main as report_main

ROOT = Path(__file__).resolve().parents[3]
VAN = ROOT / "studies" / "light_commercial_vehicle.yaml"


def hostile(marker: Path) -> str:
    return (f"![x](/etc/passwd)\n\n![y]({marker})\n\n![z](file://{marker})\n\n"
            "<script>window.pwned = 'script'</script>\n\n"
            "<img src=x onerror=\"window.pwned = 'onerror'\"> and inline ![w](" + str(marker) + ") text\n\n"
            "[click](javascript:window.pwned='link') <svg onload=\"window.pwned='svg'\"></svg>")


@pytest.fixture(scope="module")
def hostile_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hostile")
    secret = f"LOCAL-BYTES-{uuid.uuid4().hex}"
    marker = tmp / "wear_vs_speed.png"  # a figure's name, outside the run folder
    marker.write_text(secret)
    spec = yaml.safe_load(VAN.read_text())
    spec["description"] = hostile(marker)
    # the steady state alone (no search, no comparison): its page still holds both kinds of figure, an interactive
    # wear_vs_speed.png (the marker's name) and a static tyres.png embedded as data, which is what the attacks aim at
    for block in ("design", "objective", "compare"):
        del spec[block]
    study = tmp / "hostile.yaml"
    study.write_text(yaml.safe_dump(spec))
    out = tmp / "out"
    assert run_main([str(study), "--out", str(out)]) == 0
    return out, marker, secret


def local_bytes_in(page_html: str, secret: str) -> list[str]:
    """Where the secret (or /etc/passwd's first line) shows in the page, as text or inside a data URI."""
    found = []
    passwd = Path("/etc/passwd").read_text().splitlines()[0] if Path("/etc/passwd").exists() else "root:x:0:0"
    for needle in (secret, passwd):
        if needle in page_html:
            found.append(f"{needle!r} as text")
    for m in re.finditer(r"data:[^;,\"']*;base64,([A-Za-z0-9+/=]+)", page_html):
        b64 = m.group(1).rstrip("=")
        data = base64.b64decode(b64[: len(b64) // 4 * 4])
        if secret.encode() in data or passwd.encode() in data:
            found.append("inside a data URI")
    return found


def open_page(tab, path: Path):
    """``path`` loaded in the web tests' shared tab (conftest.py: copied to its address, where plotly.js is compiled
    already; every load is a new document, so a flag set by an earlier page's script does not survive into this one):
    the page, and every request it made other than the page itself."""
    page, seen, address = tab
    shutil.copyfile(path, address)
    requests: list[str] = []
    seen["requests"] = requests
    page.goto(address.as_uri())
    page.wait_for_load_state("load")
    for a in page.query_selector_all("a[href]"):  # following every link may not run script either
        href = a.get_attribute("href") or ""
        if href.startswith("javascript:"):
            pytest.fail(f"a javascript: link in the page: {href}")
    return page, [u for u in requests if u != address.as_uri()]


def test_hostile_study_text_is_escaped_in_report_md(hostile_run):
    out, marker, _ = hostile_run
    md = (out / "report.md").read_text()
    assert "<script" not in md and "<img" not in md and "<svg" not in md
    assert "![x]" not in md and "![y]" not in md and "![w]" not in md  # no image syntax from the study
    assert "&lt;script&gt;" in md  # still there, as words


def test_hostile_study_runs_no_script_and_embeds_no_local_byte(tab, hostile_run):
    out, marker, secret = hostile_run
    text = (out / "report.html").read_text()
    # the run's own figures are there, one drawn by plotly, one as a PNG inside a data URI that local_bytes_in opens
    assert '<div class="figure" data-figure="wear_vs_speed.png">' in text
    assert '<div class="figure static" data-figure="tyres.png"><img alt=' in text
    assert local_bytes_in(text, secret) == []
    page, requests = open_page(tab, out / "report.html")
    assert page.evaluate("window.pwned === undefined"), page.evaluate("window.pwned")
    assert requests == []  # no file, no network
    assert page.locator("text=<script>window.pwned").count() >= 1  # shown as text


def test_a_tampered_report_md_rebuilt_into_html_embeds_only_the_runs_figures(tab, hostile_run, tmp_path):
    out, marker, secret = hostile_run
    (out / "report.md").write_text(f"# Study `x`\n\n![a]({marker})\n\n![b](../wear_vs_speed.png)\n\n![c](/etc/passwd)\n\n"
                                   "<script>window.pwned = 'raw'</script>\n\ninline ![d](/etc/passwd) image\n")
    assert report_main([str(out)]) == 0
    text = (out / "report.html").read_text()
    assert local_bytes_in(text, secret) == []
    page, requests = open_page(tab, out / "report.html")
    assert page.evaluate("window.pwned === undefined"), page.evaluate("window.pwned")
    assert requests == []
