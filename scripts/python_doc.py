"""Runs the Python blocks of docs/python.md in order, in one namespace (as
a notebook would), in the folder --out, and checks that every figure the
page shows was drawn there. CI runs it so the walk-through cannot rot;
`--out docs/python` regenerates the page's figures.

Run: python scripts/python_doc.py [--out DIR] [--page docs/python.md]
"""

import argparse
import os
import re
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def blocks(text):
    """The ```python blocks of a markdown page, with their first line numbers."""
    out = []
    for m in re.finditer(r"^```python\n(.*?)^```$", text, re.S | re.M):
        out.append((text[: m.start()].count("\n") + 2, m.group(1)))
    return out


def figures(text):
    """The figures the page shows: names of python/<name>.png images."""
    return re.findall(r"!\[[^\]]*\]\(python/([^)]+\.png)\)", text)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--page", default=os.path.join(ROOT, "docs", "python.md"))
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "python-doc"))
    a = ap.parse_args(argv)
    page = os.path.abspath(a.page)
    with open(page) as f:
        text = f.read()
    code = blocks(text)
    if not code:
        sys.exit(f"{page}: no python blocks")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    os.chdir(out)
    for name in figures(text):
        if os.path.exists(name):
            os.remove(name)
    namespace = {"__name__": "__main__"}
    for line, src in code:
        start = time.perf_counter()
        exec(compile(src, f"{page}:{line}", "exec"), namespace)
        print(f"block at line {line}: ok ({time.perf_counter() - start:.1f} s)", flush=True)
    missing = [n for n in figures(text) if not os.path.exists(n) or os.path.getsize(n) < 1000]
    if missing:
        sys.exit(f"{page}: figures not drawn: {', '.join(missing)}")
    print(f"{len(code)} blocks ran; figures {', '.join(figures(text))} in {out}")


if __name__ == "__main__":
    main()
