#!/usr/bin/env python3
"""Lists the imports between the top-level modules of each crate and fails
on a cycle (two modules, or more, that import each other). A module is a
file or folder under src/; `crate::m` and `super::m` paths count, in test
modules too."""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates")


def top_module(src, path):
    rel = os.path.relpath(path, src).split(os.sep)
    name = rel[0][:-3] if rel[0].endswith(".rs") else rel[0]
    return None if name in ("lib", "main") else name


def imports(text, own, parent_is_root):
    text = re.sub(r"//[^\n]*", "", text)
    found = set(re.findall(r"\bcrate::([a-z_][a-z0-9_]*)", text))
    if parent_is_root:
        found |= set(re.findall(r"\bsuper::([a-z_][a-z0-9_]*)", text))
    found.discard(own)
    return found


def crate_graph(src):
    graph = {}
    for dirpath, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            path = os.path.join(dirpath, f)
            own = top_module(src, path)
            if own is None:
                continue
            # super:: from a file directly under src/ (or a folder's mod.rs)
            # names a sibling top-level module.
            depth = len(os.path.relpath(path, src).split(os.sep))
            parent_is_root = depth == 1 or (depth == 2 and f == "mod.rs")
            with open(path, encoding="utf-8") as fh:
                graph.setdefault(own, set()).update(imports(fh.read(), own, parent_is_root))
    mods = set(graph)
    return {m: {d for d in deps if d in mods} for m, deps in graph.items()}


def cycles(graph):
    out, state = [], {}

    def visit(m, stack):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                out.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])
    return out


def main():
    bad = 0
    for crate in sorted(os.listdir(ROOT)):
        src = os.path.join(ROOT, crate, "src")
        if not os.path.isdir(src):
            continue
        graph = crate_graph(src)
        edges = sum(len(v) for v in graph.values())
        found = cycles(graph)
        print(f"{crate}: {len(graph)} modules, {edges} imports between them, {len(found)} cycles")
        for c in found:
            print("  cycle: " + " -> ".join(c))
        bad += len(found)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
