#!/usr/bin/env python3
"""Renders a report's Markdown (python-markdown, Debian's python3-markdown)
and checks the result; then loads the rendered page in the browser check.

Fails (exit 1, one line per problem) unless
  * every Markdown table (a '|' header line followed by a '|---' line)
    renders as an HTML <table> whose rows all have the header's cell count;
  * every image and every relative link names an existing file;
  * no Markdown link or image syntax is left unrendered in the text;
  * the rendered page passes browser_check.py (images load, no console
    errors, no broken links).
Writes the rendered page to OUT.html (with a <base> at the report's folder).

Usage: markdown_check.py report.md OUT.html [--min-images N]
"""
import argparse
import html.parser
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import browser_check  # noqa: E402


class Collect(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tables = []  # per table: list of row cell counts (header first)
        self.images, self.links = [], []
        self.text = []
        self.in_code = 0
        self._row = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = 0
        elif tag in ("td", "th") and self._row is not None:
            self._row += 1
        elif tag == "img":
            self.images.append(a.get("src", ""))
        elif tag == "a":
            self.links.append(a.get("href", ""))
        elif tag in ("pre", "code"):
            self.in_code += 1

    def handle_endtag(self, tag):
        if tag == "tr" and self._row is not None and self.tables:
            self.tables[-1].append(self._row)
            self._row = None
        elif tag in ("pre", "code"):
            self.in_code -= 1

    def handle_data(self, data):
        if not self.in_code:
            self.text.append(data)


def markdown_tables(md_text):
    lines = md_text.splitlines()
    n, in_fence = 0, False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            in_fence = not in_fence
        if in_fence:
            continue
        if line.startswith("|") and i + 1 < len(lines) and re.match(r"^\|(\s*-+:?\|)+\s*$",
                                                                   lines[i + 1]):
            n += 1
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("markdown")
    ap.add_argument("out")
    ap.add_argument("--min-images", type=int, default=0)
    a = ap.parse_args()
    try:
        import markdown
    except ImportError:
        print("  FAIL python-markdown is missing (python3-markdown: scripts/install-deps.sh)")
        return 1
    problems = []
    with open(a.markdown, encoding="utf-8") as f:
        text = f.read()
    body = markdown.markdown(text, extensions=["tables", "fenced_code"])
    c = Collect()
    c.feed(body)
    want = markdown_tables(text)
    if len(c.tables) != want:
        problems.append(f"{want} Markdown tables, {len(c.tables)} rendered as <table>")
    for k, rows in enumerate(c.tables):
        if not rows or any(r != rows[0] for r in rows):
            problems.append(f"table {k + 1}: rows with {sorted(set(rows))} cells")
    base = os.path.dirname(os.path.abspath(a.markdown))
    for src in c.images:
        if not os.path.exists(os.path.join(base, src)):
            problems.append(f"image {src}: no such file")
    for href in c.links:
        if href and not href.startswith("#") and "://" not in href and \
                not os.path.exists(os.path.join(base, href)):
            problems.append(f"link {href}: no such file")
    plain = "".join(c.text)
    for pattern in ("](", "![", "\\|"):
        if pattern in plain:
            problems.append(f"unrendered Markdown in the text: {pattern!r}")
    page = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><base href=\"file://"
            + base + "/\"><title>report.md</title></head><body>\n" + body + "\n</body></html>\n")
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(page)
    print(f"markdown check: {a.markdown}: {len(c.tables)} tables, {len(c.images)} images, "
          f"{len(c.links)} links rendered to {a.out}")
    problems += browser_check.check(a.out, None, a.min_images, True)
    for p in problems:
        print("  FAIL " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
