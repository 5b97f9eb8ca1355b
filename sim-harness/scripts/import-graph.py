#!/usr/bin/env python3
"""The import graph of budge-sim's top-level modules, from `crate::` paths in src/.

Prints one line per module, by layer (a module's layer is one above the highest layer it
uses, so every arrow points down), with the modules it uses; then the circles (none
expected); exits 1 when there is a circle. Usage: python3 sim-harness/scripts/import-graph.py [--dot]
"""
import pathlib
import re
import sys

SRC = pathlib.Path(__file__).resolve().parent.parent / "src"
# `crate::name` anywhere in code (use lines, paths, doc links are skipped below).
PATH = re.compile(r"\bcrate::([a-z_][a-z0-9_]*)")


def module_of(path):
    rel = path.relative_to(SRC).with_suffix("")
    return rel.parts[0]


def graph():
    modules = {module_of(p) for p in SRC.rglob("*.rs")} - {"lib", "main"}
    edges = {m: set() for m in modules}
    for path in SRC.rglob("*.rs"):
        m = module_of(path)
        if m not in edges:
            continue
        for line in path.read_text().splitlines():
            code = line.split("//", 1)[0]
            for used in PATH.findall(code):
                if used in modules and used != m:
                    edges[m].add(used)
    return edges


def circles(edges):
    found, state = [], {}

    def visit(m, stack):
        state[m] = "open"
        stack.append(m)
        for n in sorted(edges[m]):
            if state.get(n) == "open":
                found.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack)
        stack.pop()
        state[m] = "done"

    for m in sorted(edges):
        if m not in state:
            visit(m, [])
    return found


def main():
    edges = graph()
    if "--dot" in sys.argv:
        print("digraph budge_sim {")
        for m in sorted(edges):
            for n in sorted(edges[m]):
                print(f'  "{m}" -> "{n}";')
        print("}")
    found = circles(edges)
    if "--dot" not in sys.argv and not found:
        layer = {}

        def layer_of(m):
            if m not in layer:
                layer[m] = 1 + max((layer_of(n) for n in edges[m]), default=-1)
            return layer[m]

        for m in sorted(edges, key=lambda m: (layer_of(m), m)):
            print(f"{layer[m]:2} {m} -> {', '.join(sorted(edges[m])) or '(nothing)'}")
    for c in found:
        print("circle: " + " -> ".join(c), file=sys.stderr)
    if not found:
        print("no circle", file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
