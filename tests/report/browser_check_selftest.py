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
    # name: (extra body, text a failure must contain; None: the page must pass)
    "good": ("", None),
    "missing_image": ('<img src="nope.png" alt="x">', "image not loaded"),
    "broken_file_link": ('<a href="absent.csv">x</a>', "broken link: absent.csv"),
    "broken_anchor": ('<a href="#nowhere">x</a>', "broken link: #nowhere"),
    "console_error": ('<script>console.error("boom")</script>', "console error: boom"),
    "exception": ('<script>null.x()</script>', "uncaught exception"),
    "off_machine": ('<img src="http://127.0.0.1:9/x.png" alt="x">', "off the machine"),
    "script": ("<script>1</script>", "<script>"),
}


def main():
    scratch = sys.argv[1]
    os.makedirs(scratch, exist_ok=True)
    with open(os.path.join(scratch, "ok.png"), "wb") as f:
        f.write(PNG)
    pages = {}
    for name, (extra, _) in CASES.items():
        pages[name] = os.path.join(scratch, name + ".html")
        with open(pages[name], "w") as f:
            f.write("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + name +
                    "</title></head><body>" + GOOD + extra + "</body></html>\n")
    failures = 0
    # One browser, every page checked as the report is (--no-script): a
    # scripted page must still fail for what its script does.
    found = browser_check.check_pages(list(pages.values()), None, 1, True)
    for n, (_, want) in CASES.items():
        problems = found[pages[n]]
        ok = not problems if want is None else any(want in p for p in problems)
        print(f"{'ok  ' if ok else 'FAIL'} {n}: {problems if problems else 'passes'}")
        failures += not ok
    print(f"{len(CASES) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
