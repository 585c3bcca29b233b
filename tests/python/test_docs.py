"""The documentation site and README.md: they build, their examples run, their pages render.

* `mkdocs build --strict` into a temporary folder (a broken link, a missing page or a
  docstring mkdocstrings cannot read fails it);
* every shell and Python code block of README.md and docs/ is run, in order, page by page,
  in a temporary folder holding links to examples/ and .venv/ (outputs land there); JSON and
  TOML blocks are parsed. Not run: the README's first block (the two install commands, which
  reinstall everything), and blocks whose fence carries `title="not run by the tests:
  REASON"`, which the site shows above the block; there may be at most MAX_NOT_RUN of them;
* the built pages are opened in a headless Chromium, and every internal href and src of the
  built HTML must exist (the Rust crates' API under rust/, which scripts/docs.sh adds after
  the build, excepted), with nothing fetched from the network.

Skipped, with the reason, when mkdocs or Chromium is missing.
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
import threading
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / ".venv" / "bin"
DOCS = ROOT / "docs"
README = ROOT / "README.md"
MAX_NOT_RUN = 5
NOT_RUN = re.compile(r'title="not run by the tests: ([^"]*)"')
INSTALL = [
    "bash scripts/install.sh && .venv/bin/dgpsolver solve examples/table_5_3.txt -o table_5_3_out",
    "bash scripts/install.sh && bash scripts/test.sh",
]
SHELL = {"sh", "bash", "shell"}
PYTHON = {"python", "py"}
RUN = SHELL | PYTHON | {"json", "toml"}
FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")


def markdown_files() -> list[Path]:
    return [README, *sorted(DOCS.rglob("*.md"))]


def code_blocks(path: Path) -> list[tuple[int, str, str, str]]:
    """(line, language, info string, body) of each fenced block of a Markdown file."""
    blocks = []
    lines = path.read_text(encoding="utf-8").splitlines()
    k = 0
    while k < len(lines):
        opening = FENCE.match(lines[k])
        if not opening:
            k += 1
            continue
        indent, fence, info = opening["indent"], opening["fence"], opening["info"].strip()
        body = []
        k += 1
        while k < len(lines) and lines[k].strip() != fence:
            body.append(lines[k][len(indent) :] if lines[k].startswith(indent) else lines[k].lstrip())
            k += 1
        language = info.split()[0].strip("{}.") if info else ""
        blocks.append((k - len(body), language, info, textwrap.dedent("\n".join(body)) + "\n"))
        k += 1
    return blocks


def relative(path: Path) -> str:
    return str(path.relative_to(ROOT))


def blocks_to_run(path: Path) -> list[tuple[int, str, str, str]]:
    """The blocks of a page that test_code_blocks_run goes through: all but the README's first
    (the install commands)."""
    blocks = code_blocks(path)
    return blocks[1:] if path == README else blocks


def pages_with_code() -> list[Path]:
    """The Markdown files with at least one shell, Python, JSON or TOML block to go through."""
    return [p for p in markdown_files() if any(b[1] in RUN for b in blocks_to_run(p))]


def not_run() -> list[tuple[str, int, str]]:
    found = []
    for path in markdown_files():
        for line, _, info, _ in code_blocks(path):
            reason = NOT_RUN.search(info)
            if reason:
                found.append((relative(path), line, reason.group(1).strip()))
    return found


def need_mkdocs() -> None:
    if not (BIN / "mkdocs").exists():
        pytest.skip("mkdocs is not installed in .venv (the docs extra: pip install -e '.[docs]')")


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("Chromium not found (apt-get install chromium, or bash scripts/install.sh as root)")


# ---- the examples in the text ---------------------------------------------------------------


def test_readme_starts_with_the_two_install_commands():
    _, language, _, body = code_blocks(README)[0]
    assert language == "sh" and body.splitlines() == INSTALL
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 250


def test_blocks_not_run_are_few_and_say_why():
    found = not_run()
    assert len(found) <= MAX_NOT_RUN, found
    assert all(reason for _, _, reason in found), found


@pytest.mark.parametrize("path", pages_with_code(), ids=relative)
def test_code_blocks_run(path, tmp_path):
    blocks = blocks_to_run(path)
    for name in ("examples", ".venv"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    for k, (line, language, info, body) in enumerate(blocks):
        where = f"{relative(path)}:{line}"
        if NOT_RUN.search(info):
            continue
        if language == "json":
            json.loads(body)
            continue
        if language == "toml":
            tomllib.loads(body)
            continue
        if language in SHELL:
            command = ["bash", "-e", "-c", body]
        elif language in PYTHON:
            script = tmp_path / f"block_{k}.py"
            script.write_text(body, encoding="utf-8")
            command = [str(BIN / "python"), script.name]
        else:
            continue
        done = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, (
            f"{where}: exit code {done.returncode}\n{body}\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"
        )


# ---- the site -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    need_mkdocs()
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    command = [str(BIN / "mkdocs"), "build", "--strict", "--quiet", "-f", str(ROOT / "mkdocs.yml"), "-d", str(out)]
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-5000:]
    return out


class _Links(HTMLParser):
    """Every href and src of a page, with its tag, and the ids it defines."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[tuple[str, str, str]] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("href", "src") and value is not None:
                self.links.append((tag, name, value))
            if name == "id" and value:
                self.ids.add(value)


def parsed(path: Path) -> _Links:
    links = _Links()
    links.feed(path.read_text(encoding="utf-8"))
    return links


def pages(site: Path) -> list[Path]:
    """The built pages, but 404.html (served at any address, its links absolute by design) and
    the Rust API."""
    return sorted(
        p for p in site.rglob("*.html") if p.name != "404.html" and p.relative_to(site).parts[0] not in ("rust",)
    )


def test_every_page_of_the_nav_is_built(site):
    built = {p.relative_to(site).with_suffix(".md").as_posix() for p in pages(site)}
    sources = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert sources <= built | {"404.md"}, sources - built


def test_no_broken_internal_link_or_image(site):
    broken = []
    ids = {}
    for page in pages(site):
        for tag, attribute, value in parsed(page).links:
            parts = urlsplit(value)
            if parts.scheme or value.startswith("//") or not (parts.path or parts.fragment):
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
            if target.is_dir():
                target = target / "index.html"
            inside = target.relative_to(site.resolve()).parts if target.is_relative_to(site.resolve()) else ()
            if inside[:1] == ("rust",):
                continue  # the Rust crates' cargo doc, copied there by scripts/docs.sh
            if not target.exists():
                broken.append(f"{page.relative_to(site)}: <{tag} {attribute}={value!r}>")
            elif parts.fragment and target.suffix == ".html" and tag == "a":
                if target not in ids:
                    ids[target] = parsed(target).ids
                if unquote(parts.fragment) not in ids[target]:
                    broken.append(f"{page.relative_to(site)}: <a href={value!r}> (no such anchor)")
    assert not broken, "\n".join(broken)


def test_nothing_is_fetched_from_the_network(site):
    remote = re.compile(r"^(https?:)?//", re.IGNORECASE)
    fetched = {
        "script": "src",
        "link": "href",
        "img": "src",
        "iframe": "src",
        "source": "src",
        "video": "src",
        "audio": "src",
    }
    found = []
    for page in pages(site):
        for tag, attribute, value in parsed(page).links:
            if fetched.get(tag) == attribute and remote.match(value.strip()):
                found.append(f"{page.relative_to(site)}: <{tag} {attribute}={value!r}>")
    for sheet in site.rglob("*.css"):
        text = sheet.read_text(encoding="utf-8", errors="replace")
        found += [
            f"{sheet.relative_to(site)}: {m}" for m in re.findall(r"(?:url\(|@import)\s*['\"]?https?://[^'\")]*", text)
        ]
    assert not found, "\n".join(found)


RENDER_CHECK = """<!doctype html>
<html><body><ol id="out"></ol><script>
const pages = PAGES;
const out = document.getElementById("out");
let next = 0;
function report(page, result) {
  const li = document.createElement("li");
  li.setAttribute("data-page", page);
  li.setAttribute("data-result", result);
  out.appendChild(li);
}
function open() {
  if (next >= pages.length) { out.setAttribute("data-done", "1"); return; }
  const page = pages[next++];
  const frame = document.createElement("iframe");
  frame.style.width = "1200px"; frame.style.height = "900px";
  frame.onload = () => setTimeout(() => {
    const d = frame.contentDocument;
    const problems = [];
    if (!d || !d.querySelector("article.md-content__inner h1")) problems.push("no article with a title");
    else {
      for (const img of d.images) {
        if (!img.complete || img.naturalWidth === 0) problems.push("image not shown: " + img.getAttribute("src"));
      }
      // the theme's script marks the document and adds a copy button to each code block
      const ran = d.documentElement.classList.contains("js-focus-visible");
      if (!ran || (d.querySelector("div.highlight pre") && !d.querySelector(".md-code__button"))) {
        problems.push("the theme's script did not run");
      }
    }
    report(page, problems.length ? problems.join("; ") : "ok");
    frame.remove();
    open();
  }, 200);
  frame.src = page;
  document.body.appendChild(frame);
}
open();
</script></body></html>
"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):
        pass


class _Results(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.results: dict[str, str] = {}
        self.done = False

    def handle_starttag(self, tag, attrs):
        d = dict(attrs)
        if tag == "li" and "data-page" in d:
            self.results[d["data-page"]] = d.get("data-result") or ""
        if tag == "ol" and d.get("data-done") == "1":
            self.done = True


def test_every_page_renders_in_a_browser(site):
    """One Chromium opens every page in turn, in a frame of a page served by a local server
    (same origin, so that it can look inside): each must show its article and title and
    every image, and the theme's script must have run."""
    browser = chromium()
    names = [p.relative_to(site).as_posix() for p in pages(site)]
    (site / "_render_check.html").write_text(RENDER_CHECK.replace("PAGES", json.dumps(names)), encoding="utf-8")
    handler = functools.partial(_QuietHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        url = f"http://127.0.0.1:{server.server_address[1]}/_render_check.html"
        command = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--virtual-time-budget=600000",
            "--window-size=1300,1000",
            "--dump-dom",
            url,
        ]
        done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    finally:
        server.shutdown()
        server.server_close()
    assert done.returncode == 0, done.stderr[-2000:]
    parsed_results = _Results()
    parsed_results.feed(done.stdout)
    assert parsed_results.done, f"the pages were not all opened: {len(parsed_results.results)} of {len(names)}"
    problems = [f"{page}: {result}" for page, result in parsed_results.results.items() if result != "ok"]
    assert set(parsed_results.results) == set(names) and not problems, "\n".join(problems)
