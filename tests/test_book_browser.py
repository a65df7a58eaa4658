"""The built book in a real browser: headless Chromium opens every page (issue 15).

For each page of ``book/_build/html`` it asserts that

- MathJax typeset every formula: every element Sphinx marked as math (``.math``) holds
  MathJax output (``mjx-container``), no MathJax error (``mjx-merror``) is shown, and no raw
  TeX (``$...$``, ``\\(``, ``\\[``, ``\\begin{``) is left in the text outside code;
- every image loaded (``naturalWidth > 0``);
- the console logged no error (console.error, an uncaught exception, a failed load);
- no request left the machine (only ``file:``, ``data:``, ``blob:``, ``about:`` or
  localhost; the browser also resolves no host name, so a remote load fails loudly);

and saves a screenshot of each page (its first 16000 px) under ``book/_build/screenshots/``.

The browser is ``/usr/bin/chromium`` (or ``$CHROMIUM``), driven through its DevTools
protocol with the standard library only (a minimal WebSocket client below). ``make test``
runs this after the book build with ``NPQFT_REQUIRE_BOOK=1`` (and installs the Debian
``chromium`` package where missing); without that variable a missing book or browser skips
the test with the reason. ``NPQFT_BOOK`` points at another book folder (e.g. a copy).
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import socket
import struct
import subprocess
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from npqft.paths import book_dir

HTML = book_dir() / "_build" / "html"
SCREENSHOTS = book_dir() / "_build" / "screenshots"
WIDTH, MAX_HEIGHT = 1200, 16000
PAGE_TIMEOUT = 90.0


def _cannot(reason: str):
    """Skip with ``reason``, or fail with it when the book is required (``make test``)."""
    if os.environ.get("NPQFT_REQUIRE_BOOK"):
        pytest.fail(reason)
    pytest.skip(reason)


def _chromium() -> str:
    exe = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(exe).exists():
        _cannot(
            f"cannot test the book in a browser: no Chromium at {exe} (install the Debian "
            "package `chromium`: `make test` does it with apt-get when run as root)"
        )
    return exe


# --------------------------------------------------------------------------------------
# a minimal WebSocket client (RFC 6455: text frames, client masking) for the DevTools
# --------------------------------------------------------------------------------------


class _WebSocket:
    def __init__(self, url: str, timeout: float):
        u = urllib.parse.urlparse(url)
        self.sock = socket.create_connection((u.hostname, u.port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\n"
                "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        self.buf = bytearray()
        while b"\r\n\r\n" not in self.buf:
            self._fill()
        end = self.buf.index(b"\r\n\r\n")
        status = bytes(self.buf[:end]).split(b"\r\n")[0]
        del self.buf[: end + 4]
        if b" 101 " not in status:
            raise ConnectionError(f"DevTools refused the WebSocket: {status!r}")

    def _fill(self) -> None:
        chunk = self.sock.recv(1 << 20)
        if not chunk:
            raise ConnectionError("DevTools closed the connection")
        self.buf += chunk

    def _read(self, n: int) -> bytes:
        while len(self.buf) < n:
            self._fill()
        out = bytes(self.buf[:n])
        del self.buf[:n]
        return out

    def _frame(self, opcode: int, data: bytes) -> None:
        head = bytearray([0x80 | opcode])
        n = len(data)
        if n < 126:
            head.append(0x80 | n)
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
        self.sock.sendall(bytes(head) + mask + body)

    def send(self, text: str) -> None:
        self._frame(0x1, text.encode())

    def recv(self) -> str:
        parts = []
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            mask = self._read(4) if b1 & 0x80 else None
            data = self._read(n)
            if mask:
                data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
            opcode = b0 & 0x0F
            if opcode == 0x8:
                raise ConnectionError("DevTools closed the WebSocket")
            if opcode == 0x9:
                self._frame(0xA, data)
                continue
            if opcode in (0x0, 0x1, 0x2):
                parts.append(data)
                if b0 & 0x80:
                    return b"".join(parts).decode()

    def close(self) -> None:
        try:
            self.sock.close()
        except OSError:
            pass


class Browser:
    """Headless Chromium on a private profile, one tab, driven by DevTools commands."""

    def __init__(self, exe: str):
        self.profile = Path(tempfile.mkdtemp(prefix="npqft-chromium-"))
        self.log = open(self.profile / "chromium.log", "w")  # noqa: SIM115
        cmd = [
            exe,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-extensions",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--allow-file-access-from-files",
            # nothing may leave the machine: no host name resolves (localhost excepted)
            "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE localhost",
            "--remote-debugging-port=0",
            f"--user-data-dir={self.profile}",
            f"--window-size={WIDTH},900",
            "about:blank",
        ]
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=self.log, stdin=subprocess.DEVNULL
        )
        self.ws = _WebSocket(self._page_socket(), timeout=PAGE_TIMEOUT)
        self.next_id = 0
        self.events: list[dict] = []
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable")

    def _page_socket(self) -> str:
        port_file = self.profile / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                log = (self.profile / "chromium.log").read_text(errors="replace")[-600:]
                _cannot(f"cannot test the book in a browser: Chromium did not start ({log!r})")
            time.sleep(0.1)
        port = port_file.read_text().split()[0]
        for _ in range(100):
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
            time.sleep(0.1)
        raise RuntimeError("Chromium opened no page target")

    def call(self, method: str, **params):
        """Send a DevTools command and return its result (events seen meanwhile are kept)."""
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)

    def wait_event(self, method: str, timeout: float = PAGE_TIMEOUT) -> None:
        deadline = time.monotonic() + timeout
        while not any(e["method"] == method for e in self.events):
            if time.monotonic() > deadline:
                raise TimeoutError(f"no {method} within {timeout:g} s")
            self.events.append(json.loads(self.ws.recv()))

    def evaluate(self, expression: str):
        r = self.call(
            "Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True
        )
        if "exceptionDetails" in r:
            raise RuntimeError(f"page script failed: {r['exceptionDetails']}")
        return r["result"].get("value")

    def close(self) -> None:
        if getattr(self, "ws", None):
            self.ws.close()
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


#: Runs in the page once it has loaded: waits for MathJax and the images, then reports.
INSPECT = r"""
(async () => {
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const math = document.querySelectorAll('.math');
  let mathjax = 'absent';
  const loads = document.querySelector('script[src*="mathjax" i]') !== null;
  for (let i = 0; loads && i < 200 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++)
    await sleep(100);
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
    mathjax = 'typeset';
  }
  const imgs = Array.from(document.images);
  imgs.forEach((i) => { i.loading = 'eager'; });
  await Promise.race([
    Promise.all(imgs.map((i) => i.complete ? null : new Promise((r) => {
      i.addEventListener('load', r); i.addEventListener('error', r); }))),
    sleep(30000)]);
  const skip = 'SCRIPT,STYLE,PRE,CODE,TEXTAREA,MJX-CONTAINER,MJX-ASSISTIVE-MML,KBD,SAMP';
  const tex = /\$[^$\s][^$]*\$|\$\$|\\\(|\\\)|\\\[|\\\]|\\begin\{|\\frac\{/;
  const raw = [];
  const walk = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walk.nextNode(); n; n = walk.nextNode()) {
    let p = n.parentElement, skipped = false;
    for (; p; p = p.parentElement)
      if (skip.split(',').includes(p.tagName) || p.classList.contains('highlight')) {
        skipped = true; break; }
    const m = skipped ? null : tex.exec(n.textContent);
    if (m) raw.push(n.textContent.slice(Math.max(0, m.index - 30), m.index + 50).trim());
  }
  return {
    mathjax,
    math: math.length,
    untypeset: Array.from(math).filter((m) => !m.querySelector('mjx-container'))
      .map((m) => m.textContent.trim().slice(0, 80)),
    merror: Array.from(document.querySelectorAll('mjx-merror'))
      .map((m) => (m.getAttribute('data-mjx-error') || m.textContent).slice(0, 80)),
    raw,
    images: imgs.length,
    broken: imgs.filter((i) => !(i.complete && i.naturalWidth > 0))
      .map((i) => i.getAttribute('src')),
    height: Math.max(document.documentElement.scrollHeight, document.body.scrollHeight),
  };
})()
"""

LOCAL_SCHEMES = {"file", "data", "blob", "about", "chrome", "devtools"}
LOCAL_HOSTS = {"localhost", "127.0.0.1", "::1", "[::1]"}


def _is_local(url: str) -> bool:
    u = urllib.parse.urlparse(url)
    return u.scheme in LOCAL_SCHEMES or (
        u.scheme in {"http", "https", "ws", "wss"} and u.hostname in LOCAL_HOSTS
    )


def _console_errors(events: list[dict]) -> list[str]:
    out = []
    for e in events:
        p = e.get("params", {})
        if e["method"] == "Runtime.consoleAPICalled" and p.get("type") in {"error", "assert"}:
            args = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
            out.append(f"console.{p['type']}: {args[:200]}")
        elif e["method"] == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            text = d.get("exception", {}).get("description") or d.get("text", "")
            out.append(f"uncaught: {str(text).splitlines()[0][:200]}")
        elif e["method"] == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            out.append(f"{entry.get('text', '')[:200]} {entry.get('url', '')}".strip())
    return out


def inspect_page(browser: Browser, page: Path, screenshot: Path | None = None) -> dict:
    """Open ``page`` and return what is wrong with it (empty lists when nothing is)."""
    browser.events.clear()
    browser.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=900,
                 deviceScaleFactor=1, mobile=False)  # fmt: skip
    browser.call("Page.navigate", url=page.resolve().as_uri())
    browser.wait_event("Page.loadEventFired")
    report = browser.evaluate(INSPECT)
    time.sleep(0.2)  # late console messages of the load
    browser.call("Runtime.evaluate", expression="0")
    requests = [
        e["params"]["request"]["url"]
        for e in browser.events
        if e["method"] == "Network.requestWillBeSent"
    ]
    report["remote"] = sorted({u for u in requests if not _is_local(u)})
    report["console"] = _console_errors(browser.events)
    report["requests"] = len(requests)
    if screenshot is not None:
        height = int(min(max(report["height"], 900), MAX_HEIGHT))
        browser.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=height,
                     deviceScaleFactor=1, mobile=False)  # fmt: skip
        shot = browser.call("Page.captureScreenshot", format="png")
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        screenshot.write_bytes(base64.b64decode(shot["data"]))
    return report


def problems(report: dict) -> list[str]:
    """One line per problem of a page report (empty: the page is fine)."""
    out = []
    if report["math"] and report["mathjax"] != "typeset":
        out.append(f"{report['math']} formulas but MathJax did not start")
    out += [f"formula not typeset: {t!r}" for t in report["untypeset"][:5]]
    out += [f"MathJax error: {t!r}" for t in report["merror"][:5]]
    out += [f"raw TeX in the text: {t!r}" for t in report["raw"][:5]]
    out += [f"image did not load: {s}" for s in report["broken"][:5]]
    out += [f"console error: {c}" for c in report["console"][:5]]
    out += [f"request left the machine: {u}" for u in report["remote"][:5]]
    return out


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    b = Browser(exe)
    yield b
    b.close()


def _pages() -> list[Path]:
    if not (HTML / "index.html").exists():
        _cannot(f"cannot test the book in a browser: it has not been built ({HTML} is missing)")
    return sorted(
        p for p in HTML.rglob("*.html") if not p.relative_to(HTML).parts[0].startswith("_")
    )


def test_the_checks_catch_what_they_should(browser, tmp_path):
    # a page with every fault: raw TeX, a broken image, a console error, a remote script
    bad = tmp_path / "bad.html"
    bad.write_text(
        "<html><body><p>the loop gain $L = G P$ and \\(x\\)</p>"
        '<img src="missing.png"><script>console.error("boom")</script>'
        '<script src="https://cdn.example.org/x.js"></script></body></html>'
    )
    good = tmp_path / "good.html"
    good.write_text("<html><body><p>costs 5 $ each</p><pre>$x$ in code</pre></body></html>")
    r = inspect_page(browser, bad)
    found = "\n".join(problems(r))
    assert "raw TeX in the text: 'the loop gain $L = G P$ and \\\\(x\\\\)'" in found, found
    assert "image did not load: missing.png" in found, found
    assert "console error: console.error: boom" in found, found
    assert "request left the machine: https://cdn.example.org/x.js" in found, found
    assert problems(inspect_page(browser, good)) == []


def test_every_page_renders_in_chromium(browser):
    pages = _pages()
    assert pages, f"no pages in {HTML}"
    failures, summary = {}, []
    for page in pages:
        rel = page.relative_to(HTML)
        shot = SCREENSHOTS / rel.with_suffix(".png")
        report = inspect_page(browser, page, shot)
        summary.append(
            f"{rel}: {report['math']} formulas, {report['images']} images, "
            f"{report['requests']} requests"
        )
        if problems(report):
            failures[str(rel)] = problems(report)
    print("\n".join(summary))
    assert not failures, "pages with problems:\n" + "\n".join(
        f"  {page}: " + "; ".join(lines) for page, lines in failures.items()
    )
