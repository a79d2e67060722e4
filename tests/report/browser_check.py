#!/usr/bin/env python3
"""Loads a page in headless Chromium and checks what a reader would see.

Fails (exit 1, one line per problem) unless
  * every <img> has loaded (complete, natural width > 0), and there are at
    least --min-images of them;
  * every link resolves: an in-page #anchor names an element, a relative
    link names an existing file; no link and no request leaves the machine
    (the page is self-contained: file: and data: URLs only);
  * nothing was written to the console as an error, no script threw, no
    resource failed to load;
  * with --no-script (the report's case), the page has no <script> at all.
Saves a full-page screenshot (--screenshot FILE).

Talks to Chromium over --remote-debugging-pipe (the DevTools protocol on
file descriptors 3 and 4, JSON messages ending in NUL): Python's standard
library only.

Usage: browser_check.py PAGE.html [--screenshot OUT.png] [--min-images N] [--no-script]
"""
import argparse
import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.parse

TIMEOUT_S = 60


def chromium():
    for c in (os.environ.get("FTSIM_CHROMIUM"), "/usr/lib/chromium/chromium",
              shutil.which("chromium"), shutil.which("chromium-browser")):
        if c and os.path.exists(c):
            return c
    return None


class Browser:
    def __init__(self, exe, profile):
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()
        # High, close-on-exec copies; dup2 makes the inheritable fds 3 and 4.
        hr = fcntl.fcntl(to_child_r, fcntl.F_DUPFD_CLOEXEC, 10)
        hw = fcntl.fcntl(from_child_w, fcntl.F_DUPFD_CLOEXEC, 10)

        def fds():
            os.dup2(hr, 3)
            os.dup2(hw, 4)

        self.stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--no-default-browser-check", "--disable-extensions", "--disable-sync",
             "--disable-background-networking", "--remote-debugging-pipe",
             "--user-data-dir=" + profile, "--window-size=1280,1000", "about:blank"],
            preexec_fn=fds, close_fds=False, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=self.stderr)
        for fd in (to_child_r, from_child_w, hr, hw):
            os.close(fd)
        self.buf = b""
        self.next_id = 0
        self.events = []
        self.deadline = time.time() + TIMEOUT_S

    def _read(self, until):
        while True:
            while b"\0" in self.buf:
                raw, self.buf = self.buf.split(b"\0", 1)
                m = json.loads(raw)
                if "id" not in m:
                    self.events.append(m)
                if until(m):
                    return m
            left = self.deadline - time.time()
            if left <= 0:
                raise TimeoutError(f"no answer from Chromium within {TIMEOUT_S} s")
            ready, _, _ = select.select([self.from_child], [], [], left)
            if ready:
                data = os.read(self.from_child, 1 << 20)
                if not data:
                    raise EOFError("Chromium closed the DevTools pipe")
                self.buf += data

    def call(self, method, params=None, session=None):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_child, json.dumps(msg).encode() + b"\0")
        i = self.next_id
        m = self._read(lambda m: m.get("id") == i)
        if "error" in m:
            raise RuntimeError(f"{method}: {m['error']}")
        return m.get("result", {})

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:  # noqa: BLE001 - closing anyway
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


CHECK_JS = """JSON.stringify({
  images: [...document.images].map(i => ({src: i.currentSrc || i.src, complete: i.complete,
                                          width: i.naturalWidth})),
  links: [...document.querySelectorAll('a[href]')].map(a => ({href: a.getAttribute('href'),
                                                               url: a.href})),
  ids: [...document.querySelectorAll('[id]')].map(e => e.id),
  scripts: document.scripts.length,
  title: document.title,
  height: Math.max(document.body.scrollHeight, document.documentElement.scrollHeight),
})"""


def local(url):
    return url.startswith("file:") or url.startswith("data:") or url.startswith("about:") \
        or url.startswith("chrome") or url.startswith("devtools:")


def check_pages(pages, screenshot=None, min_images=0, no_script=False):
    """Checks each page in one browser; returns {page: [problems]}. The
    screenshot, when asked for, is of the first page."""
    exe = chromium()
    if not exe:
        return {p: ["no Chromium found (install it with scripts/install-deps.sh)"] for p in pages}
    out = {}
    with tempfile.TemporaryDirectory(prefix="ftsim-browser-") as profile:
        b = Browser(exe, profile)
        try:
            for n, page in enumerate(pages):
                out[page] = check_one(b, page, screenshot if n == 0 else None, min_images,
                                      no_script)
        finally:
            b.close()
    return out


def check(page, screenshot=None, min_images=0, no_script=False):
    return check_pages([page], screenshot, min_images, no_script)[page]


def check_one(b, page, screenshot, min_images, no_script):
    page = os.path.abspath(page)
    if not os.path.exists(page):
        return [f"{page}: no such file"]
    problems = []
    url = "file://" + urllib.parse.quote(page)
    target = b.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    s = b.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log", "Network"):
        b.call(domain + ".enable", None, s)
    b.call("Page.navigate", {"url": url}, s)
    b._read(lambda m: m.get("method") == "Page.loadEventFired" and m.get("sessionId") == s)
    # Let late console messages and failed loads arrive.
    time.sleep(0.3)
    r = b.call("Runtime.evaluate", {"expression": CHECK_JS, "returnByValue": True}, s)
    state = json.loads(r["result"]["value"])
    if screenshot:
        height = min(int(state["height"]), 16000)
        b.call("Emulation.setDeviceMetricsOverride",
               {"width": 1280, "height": height, "deviceScaleFactor": 1, "mobile": False}, s)
        shot = b.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True},
                      s)
        os.makedirs(os.path.dirname(os.path.abspath(screenshot)), exist_ok=True)
        with open(screenshot, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
    b.call("Target.closeTarget", {"targetId": target})
    for e in b.events:
        if e.get("sessionId") != s:
            continue
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            problems.append(f"console error: {text}")
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            problems.append("uncaught exception: " + d.get("exception", {}).get(
                "description", d.get("text", "")))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            problems.append(f"console error ({entry.get('source')}): {entry.get('text')} "
                            f"{entry.get('url', '')}".rstrip())
        elif m == "Network.loadingFailed" and not p.get("canceled"):
            problems.append(f"failed to load ({p.get('type')}): {p.get('errorText')}")
        elif m == "Network.requestWillBeSent":
            u = p.get("request", {}).get("url", "")
            if not local(u):
                problems.append(f"request off the machine (not self-contained): {u}")
    images = state["images"]
    for i in images:
        if not i["complete"] or i["width"] <= 0:
            problems.append(f"image not loaded: {i['src']}")
    if len(images) < min_images:
        problems.append(f"{len(images)} images; expected at least {min_images}")
    ids = set(state["ids"])
    for link in state["links"]:
        href, full = link["href"], link["url"]
        if href.startswith("#"):
            if href[1:] not in ids:
                problems.append(f"broken link: {href} (no element with that id)")
        elif full.startswith("file:"):
            path = urllib.parse.unquote(urllib.parse.urlparse(full).path)
            if not os.path.exists(path):
                problems.append(f"broken link: {href} ({path} does not exist)")
        elif not local(full):
            problems.append(f"link off the machine (not self-contained): {href}")
    if no_script and state["scripts"] > 0:
        problems.append(f"{state['scripts']} <script> element(s); the page must read without "
                        "JavaScript")
    print(f"browser check: {page}: {len(images)} images, {len(state['links'])} links, "
          f"{len(problems)} problem(s)" + (f", screenshot {screenshot}" if screenshot else ""))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page")
    ap.add_argument("--screenshot")
    ap.add_argument("--min-images", type=int, default=0)
    ap.add_argument("--no-script", action="store_true")
    a = ap.parse_args()
    problems = check(a.page, a.screenshot, a.min_images, a.no_script)
    for p in problems:
        print("  FAIL " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
