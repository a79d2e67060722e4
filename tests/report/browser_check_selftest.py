#!/usr/bin/env python3
"""The browser check must fail when a reader would see something wrong:
pages with a missing image, a broken file link, a broken anchor, a console
error, an uncaught exception, a request off the machine and a script each
fail it, naming the problem; a sound page passes. One browser for all.

Usage: browser_check_selftest.py SCRATCH_DIR
"""
import base64
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import browser_check  # noqa: E402

# A 1x1 PNG.
PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGA"
                       "hKmMIQAAAABJRU5ErkJggg==")
GOOD = ('<h1 id="top">t</h1><img src="ok.png" alt="ok"><a href="#top">top</a> '
        '<a href="ok.png">file</a>')
CASES = {
    # name: (extra body, --no-script, text the failure must contain)
    "good": ("", True, None),
    "missing_image": ('<img src="nope.png" alt="x">', True, "image not loaded"),
    "broken_file_link": ('<a href="absent.csv">x</a>', True, "broken link: absent.csv"),
    "broken_anchor": ('<a href="#nowhere">x</a>', True, "broken link: #nowhere"),
    "console_error": ('<script>console.error("boom")</script>', False, "console error: boom"),
    "exception": ('<script>null.x()</script>', False, "uncaught exception"),
    "off_machine": ('<img src="http://127.0.0.1:9/x.png" alt="x">', True, "off the machine"),
    "script": ("<script>1</script>", True, "<script>"),
}


def main():
    scratch = sys.argv[1]
    os.makedirs(scratch, exist_ok=True)
    with open(os.path.join(scratch, "ok.png"), "wb") as f:
        f.write(PNG)
    pages = {}
    for name, (extra, _, _) in CASES.items():
        pages[name] = os.path.join(scratch, name + ".html")
        with open(pages[name], "w") as f:
            f.write("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + name +
                    "</title></head><body>" + GOOD + extra + "</body></html>\n")
    failures = 0
    # --no-script per case: the script cases must be judged on what they do.
    for strict in (True, False):
        names = [n for n, c in CASES.items() if c[1] == strict]
        found = browser_check.check_pages([pages[n] for n in names], None, 1, strict)
        for n in names:
            problems, want = found[pages[n]], CASES[n][2]
            ok = not problems if want is None else any(want in p for p in problems)
            print(f"{'ok  ' if ok else 'FAIL'} {n}: {problems if problems else 'passes'}")
            failures += not ok
    print(f"{len(CASES) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
