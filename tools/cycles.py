#!/usr/bin/env python3
"""Import cycles between the modules of a Rust crate's source folder.

usage: python3 tools/cycles.py DIR [DIR ...]     (e.g. `src`, `src host/src`)

A module is a file (`a/b.rs` and `a/b/mod.rs` are `a::b`; `lib.rs`, `main.rs` the root). An edge
`a -> b` is a path `crate::b::..` (in a `use` or inline) or `super::..` in a file of `a`, resolved
to the longest module it names, outside `#[cfg(test)]` modules, `#[cfg(doc)]` imports and comments. Modules are compared
level by level: at the top level a folder module and everything below it is one node; inside a
folder its direct children are the nodes. Prints every group of modules that depend on each
other in a circle and exits 1 if there is one.
"""
import os
import re
import sys


def sources(src):
    for dp, _, fs in os.walk(src):
        for f in sorted(fs):
            if f.endswith(".rs"):
                yield os.path.join(dp, f)


def module_of(src, path):
    parts = os.path.relpath(path, src)[:-3].split(os.sep)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return tuple(parts)


def without_tests_and_comments(text):
    text = re.sub(r"//[^\n]*", "", text)
    out, i = [], 0
    lines = text.split("\n")
    while i < len(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", lines[i]) and i + 1 < len(lines) and re.match(r"\s*(pub(\([^)]*\))? )?mod \w+\s*\{", lines[i + 1]):
            depth, i = 0, i + 1
            while i < len(lines):
                depth += lines[i].count("{") - lines[i].count("}")
                i += 1
                if depth <= 0:
                    break
            continue
        if re.match(r"\s*#\[cfg\(doc\)\]", lines[i]) and i + 1 < len(lines) and lines[i + 1].lstrip().startswith("use "):
            # A `use` for documentation links only: no dependency of the code.
            i += 1
            while i < len(lines) and not lines[i - 1].rstrip().endswith(";"):
                i += 1
            continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def split_braces(s):
    """`a::{b, c::{d, e}}` -> ['a::b', 'a::c::d', 'a::c::e']"""
    s = s.strip()
    m = re.match(r"^((?:\w+::)*)\{(.*)\}$", s, re.S)
    if not m:
        return [re.sub(r"\s+as\s+\w+$", "", s)]
    head, body, parts, depth, cur = m.group(1), m.group(2), [], 0, ""
    for ch in body:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += (ch == "{") - (ch == "}")
        cur += ch
    parts.append(cur)
    return [head + q for p in parts if p.strip() for q in split_braces(p)]


def paths(text):
    flat = re.sub(r"\s+", " ", text)
    for m in re.finditer(r"\buse (crate|super)::([^;]*);", flat):
        for p in split_braces(m.group(2)):
            yield m.group(1), p
    for m in re.finditer(r"\b(crate|super)::((?:\w+::)*\w+)", flat):
        yield m.group(1), m.group(2)


def components(nodes, edges):
    """Strongly connected components of more than one node (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            c = []
            while True:
                w = stack.pop()
                on.discard(w)
                c.append(w)
                if w == v:
                    break
            if len(c) > 1:
                out.append(sorted(c))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def cycles(src):
    mods = {module_of(src, f): f for f in sources(src)}
    deps = {}
    for m, f in mods.items():
        with open(f, encoding="utf-8", errors="replace") as fh:
            text = without_tests_and_comments(fh.read())
        for base, p in paths(text):
            segs = [s for s in p.split("::") if s and s != "self"]
            if base == "super":
                segs = list(m[:-1]) + segs
            target = next((tuple(segs[:k]) for k in range(len(segs), 0, -1) if tuple(segs[:k]) in mods), ())
            if target and target != m:
                deps.setdefault(m, set()).add(target)
    found = []
    for prefix in sorted({m[:-1] for m in mods if m}, key=lambda p: (len(p), p)):
        level = len(prefix)
        inside = lambda m: len(m) > level and m[:level] == prefix
        nodes = {m[: level + 1] for m in mods if inside(m)}
        edges = {}
        for a, bs in deps.items():
            for b in bs:
                if inside(a) and inside(b) and a[: level + 1] != b[: level + 1]:
                    edges.setdefault(a[: level + 1], set()).add(b[: level + 1])
        found += components(nodes, edges)
    return found


def main(dirs):
    bad = 0
    for d in dirs or ["src"]:
        for c in cycles(d):
            print(f"cycle in {d}: " + " <-> ".join("::".join(m) for m in c))
            bad += 1
    print(f"{bad} import cycle(s) in {', '.join(dirs or ['src'])}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
