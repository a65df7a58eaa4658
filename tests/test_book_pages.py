"""The built book as a reader sees it (issue 16): no raw TeX, truncated notes, build paths,
python-control reprs or unformatted floats on any page.

Reads ``book/_build/html/**/*.html`` (parsed with the standard library's ``html.parser``). Like
``tests/test_book_offline.py`` it runs after ``npqft book`` (``NPQFT_REQUIRE_BOOK=1`` makes a
missing book a failure; ``NPQFT_BOOK_HTML`` reads another build); in a plain pytest run
before the book exists it is skipped. The
detector itself is tested on small HTML strings and always runs.
"""

from __future__ import annotations

import os
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from npqft.paths import book_dir

#: The built book; ``NPQFT_BOOK_HTML`` points the test at another build (e.g. a trial build).
HTML = Path(os.environ.get("NPQFT_BOOK_HTML") or book_dir() / "_build" / "html")

#: Elements whose text is never read by a person as text.
_SKIP_TAGS = {"script", "style", "head", "title", "svg", "math"}
#: Classes of the containers MathJax typesets (Sphinx: ``span/div.math``; MathJax output).
_MATH_CLASSES = {"math", "MathJax", "MathJax_Display", "mjx-container", "MathJax_Preview"}
#: Class of the input (source code) part of a notebook cell in myst-nb's HTML.
_INPUT_CLASSES = {"cell_input"}
_VOID = {
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
    "track", "wbr",
}  # fmt: skip

TEX_COMMAND = re.compile(
    r"\\(?:omega|Omega|alpha|beta|gamma|Gamma|delta|Delta|zeta|eta|theta|tau|phi|Phi|pi|"
    r"sigma|mu|lambda|frac|tfrac|dfrac|mathrm|mathcal|mathbf|text|left|right|sqrt|sum|int|"
    r"cdot|times|le|ge|leq|geq|infty|angle|big|Big|approx|pm|ln|log|cos|sin|exp)(?![A-Za-z])"
)
#: ``$...$`` holding TeX (a backslash, ^ or _): dollars around plain words are left alone.
TEX_DOLLARS = re.compile(r"\$[^$\n]*[\\^_{][^$\n]*\$")
ABSOLUTE_PATH = re.compile(r"(?<![\w.])/(?:work|tmp|root|home)/")
CONTROL_REPR = re.compile(
    r"sys\[\d*\]|Inputs \(\d+\)|<TransferFunction|<StateSpace|<LinearIOSystem"
)
#: numpy/pandas exponent format (``1.010101e+00``); ``7.476e-06`` from ``:.4g`` is fine.
RAW_FLOAT = re.compile(r"(?<![\w.])-?\d\.\d{5,}e[+-]\d{2}(?![\w])")
TRUNCATED = ("…", "...")


class _PageText(HTMLParser):
    """Collects text nodes with their context: inside math, code input, a table cell."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, set[str]]] = []
        self.texts: list[tuple[str, dict]] = []  # (text, context flags)
        self.cells: list[str] = []  # text of each table cell
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag in _VOID:
            return
        classes = set((dict(attrs).get("class") or "").split())
        self.stack.append((tag, classes))
        if tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in _VOID:
            return
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append("".join(self._cell).strip())
            self._cell = None
        for i in range(len(self.stack) - 1, -1, -1):  # tolerate unclosed tags
            if self.stack[i][0] == tag:
                del self.stack[i:]
                break

    def handle_data(self, data):
        if not data.strip():
            return
        tags = {t for t, _ in self.stack}
        classes = set().union(*(c for _, c in self.stack)) if self.stack else set()
        if tags & _SKIP_TAGS:
            return
        ctx = {
            "math": bool(classes & _MATH_CLASSES) or any(c.startswith("mjx") for c in classes),
            "code_input": bool(classes & _INPUT_CLASSES),
        }
        self.texts.append((data, ctx))
        if self._cell is not None and not ctx["math"]:
            self._cell.append(data)


def page_problems(html: str) -> list[tuple[str, str]]:
    """What a reader should not see on one page: ``[(kind, excerpt), ...]``.

    Kinds: ``"raw TeX"`` (a TeX command or ``$...$`` in text outside the math containers
    and outside code), ``"truncated note"`` (a table cell ending in … or ...),
    ``"absolute path"`` (/work/, /tmp/, /root/, /home/ anywhere, code included),
    ``"python-control repr"`` and ``"raw float"`` (``1.010101e+00``) outside code.
    """
    parser = _PageText()
    parser.feed(html)
    parser.close()
    found = []

    def add(kind, text, m):
        lo, hi = max(m.start() - 30, 0), min(m.end() + 30, len(text))
        found.append((kind, text[lo:hi].strip()))

    for text, ctx in parser.texts:
        for m in ABSOLUTE_PATH.finditer(text):
            add("absolute path", text, m)
        if ctx["math"] or ctx["code_input"]:
            continue
        for pattern, kind in (
            (TEX_DOLLARS, "raw TeX"),
            (TEX_COMMAND, "raw TeX"),
            (CONTROL_REPR, "python-control repr"),
            (RAW_FLOAT, "raw float"),
        ):
            m = pattern.search(text)
            if m:
                add(kind, text, m)
    for cell in parser.cells:
        if cell.endswith(TRUNCATED):
            found.append(("truncated note", cell[-60:]))
    return found


# --- the detector on small pages: it must be able to fail --------------------------------


def _wrap(body: str) -> str:
    return f"<html><head><title>$\\omega$</title></head><body>{body}</body></html>"


def test_clean_page_has_no_problems():
    body = (
        '<p>The speed <span class="math notranslate nohighlight">\\(\\omega_n\\)</span> '
        "is 4.1 rad/s; it costs $5 and $6.</p>"
        '<div class="math notranslate nohighlight">\\[T = \\frac{L}{1+L}\\]</div>'
        '<div class="cell_input"><pre>x = 1.010101e+00  # \\omega, $a_b$</pre></div>'
        "<table><tr><td>agrees</td><td>1.01</td></tr></table>"
        "<script>var p = '/work/x'; MathJax = {tex: '\\\\omega'}</script>"
        '<a href="/work/ignored">a link</a>'
    )
    assert page_problems(_wrap(body)) == []


@pytest.mark.parametrize(
    "body, kind",
    [
        ("<ul><li>\\omega_n^2)$ with $\\zeta = 0.3$</li></ul>", "raw TeX"),
        ("<p>Findings: $|T(j\\omega)|$ stays below</p>", "raw TeX"),
        ("<pre>the loop $T_L$ is</pre>", "raw TeX"),
        ("<table><tr><td>the 0.5 Hz energy is shared by…</td></tr></table>", "truncated note"),
        ("<table><tr><th>note</th><td>cut here...</td></tr></table>", "truncated note"),
        ('<div class="cell_input"><pre>output_dir = "/tmp/book/ch03"</pre></div>', "absolute path"),
        ("<p>written to /work/main/results</p>", "absolute path"),
        ("<pre>sys[659]: Inputs (1): ['u[0]']</pre>", "python-control repr"),
        ("<pre>&lt;TransferFunction&gt;: sys[3]</pre>", "python-control repr"),
        ("<table><tr><td>1.010101e+00</td></tr></table>", "raw float"),
    ],
)
def test_detector_finds_each_kind(body, kind):
    problems = page_problems(_wrap(body))
    assert kind in {k for k, _ in problems}, problems


def test_detector_reads_math_inside_mathjax_output_as_math():
    body = '<mjx-container class="MathJax"><mjx-math>\\omega</mjx-math></mjx-container>'
    assert page_problems(_wrap(body)) == []


# --- the built book ----------------------------------------------------------------------


def _pages():
    if not (HTML / "index.html").exists():
        if os.environ.get("NPQFT_REQUIRE_BOOK"):
            pytest.fail(f"the book has not been built: {HTML / 'index.html'} is missing")
        pytest.skip(f"book not built yet ({HTML} has no index.html; run `npqft book`)")
    pages = sorted(p for p in HTML.rglob("*.html") if "_static" not in p.parts)
    return [p for p in pages if p.name not in ("search.html", "genindex.html")]


def test_no_page_shows_plumbing():
    pages = _pages()
    assert pages
    offenders = {}
    for page in pages:
        problems = page_problems(page.read_text(errors="replace"))
        if problems:
            offenders[str(page.relative_to(HTML))] = problems[:5]
    assert not offenders, "pages show what a reader should not see:\n" + "\n".join(
        f"{page}: {problems}" for page, problems in offenders.items()
    )
