#!/usr/bin/env python3
"""The structure's signals (issue "One house"): import circles between the modules of a Rust
source tree, its largest files and its longest functions.

    python3 scripts/structure.py [src] [crate-root-name]

A module's imports are the `crate::`, `super::` and `self::` paths its file names (comments and
its `#[cfg(test)] mod tests` left out), each resolved to the deepest module file it reaches; a
path to a module's own ancestor is not an edge (a child may use its parent). Circles are the
strongly connected components of that graph with more than one module. A function's length
runs from its `fn` line to the closing brace at its own indentation."""

import glob
import os
import re
import sys


def modules(root):
    files = glob.glob(os.path.join(root, "**", "*.rs"), recursive=True)
    out = {}
    for f in files:
        path = os.path.relpath(f, root)[:-3].split(os.sep)
        if path[-1] in ("mod", "lib", "main"):
            path = path[:-1]
        out[tuple(path)] = f
    return out


def resolve(mods, current, path):
    if path[0] == "crate":
        base, path = [], path[1:]
    elif path[0] == "super":
        base = list(current)
        while path and path[0] == "super":
            base, path = base[:-1], path[1:]
    elif path[0] == "self":
        base, path = list(current), path[1:]
    else:
        return None
    full = base + path
    for k in range(len(full), -1, -1):
        if tuple(full[:k]) in mods:
            return tuple(full[:k])
    return None


def edges(mods):
    graph = {}
    for m, f in mods.items():
        text = re.sub(r"//[^\n]*", "", open(f).read())
        text = re.sub(r"#\[cfg\(test\)\]\s*mod tests\s*\{.*", "", text, flags=re.S)
        deps = set()
        def add(r):
            if r is not None and r != m and not (len(r) < len(m) and m[: len(r)] == r):
                deps.add(r)
        for used in re.findall(r"\b((?:crate|super|self)(?:::\w+)+)", text):
            add(resolve(mods, m, used.split("::")))
        for base, items in re.findall(r"\b((?:crate|super)(?:::\w+)*)::\{([^}]*)\}", text):
            for item in items.split(","):
                item = item.strip().split("::")[0].split(" ")[0]
                if item:
                    add(resolve(mods, m, base.split("::") + [item]))
        graph[m] = deps
    return graph


def circles(graph):
    sys.setrecursionlimit(10000)
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]
    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(component)
    for v in graph:
        if v not in index:
            visit(v)
    return found


def functions(root):
    out = []
    for f in glob.glob(os.path.join(root, "**", "*.rs"), recursive=True):
        lines = open(f).read().split("\n")
        for i, line in enumerate(lines):
            m = re.match(r"^(\s*)(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)", line)
            if not m:
                continue
            indent = m.group(1)
            for j in range(i + 1, len(lines)):
                if lines[j] == indent + "}":
                    out.append((j - i + 1, f, m.group(7)))
                    break
    return sorted(out, reverse=True)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "src"
    mods = modules(root)
    found = circles(edges(mods))
    print(f"import circles in {root}: {len(found)}")
    for c in found:
        print("  " + " <-> ".join("::".join(m) for m in c))
    sizes = sorted(((sum(1 for _ in open(f)), f) for f in mods.values()), reverse=True)
    print("largest files:")
    for n, f in sizes[:5]:
        print(f"  {n:5} {f}")
    print("longest functions:")
    for n, f, name in functions(root)[:5]:
        print(f"  {n:5} {f} {name}")


if __name__ == "__main__":
    main()
