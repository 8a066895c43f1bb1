"""Architecture metrics of the ibfsi package (issue 14's before/after list).

    python tools/arch_metrics.py [--json]

Prints: modules over 400 lines, functions over 60 lines, import cycles between ibfsi modules
(module-level and function-level imports both count), files that read dotted case keys
(``case["section.key"]``), and pairs of repeated code blocks of six or more lines (normalised
whitespace, ignoring blank lines, comments and docstring-only lines).
"""

from __future__ import annotations

import ast
import json
import re
import sys
from collections import defaultdict
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "ibfsi"
ALL_MODULES: set[str] = set()
DOTTED = re.compile(r"""\[\s*["'][a-z_]+\.[a-z_.]+["']\s*\]""")


def modules():
    """All modules of the package."""
    return sorted(p for p in PKG.rglob("*.py"))


def modname(p: Path) -> str:
    rel = p.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(p: Path, tree) -> set[str]:
    me = modname(p).split(".")
    pkg = me if p.name == "__init__.py" else me[:-1]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("ibfsi")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("ibfsi"):
                continue
            subs = {f"{mod}.{a.name}" for a in node.names} & ALL_MODULES
            out |= subs   # "from . import x" names the submodule x, not the package
            if len(subs) < len(node.names):
                out.add(mod)
    return out


def cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, comps, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in list(graph):
        if v not in index:
            visit(v)
    return comps


def normalised_lines(p: Path):
    out = []
    in_doc = False
    for i, line in enumerate(p.read_text().splitlines(), 1):
        t = line.strip()
        if t.count('"""') == 1:
            in_doc = not in_doc
            continue
        if in_doc or not t or t.startswith("#") or (t.startswith('"""') and t.endswith('"""')):
            continue
        out.append((i, re.sub(r"\s+", " ", t)))
    return out


def repeated_blocks(files, k=6):
    seen = defaultdict(list)
    for p in files:
        lines = normalised_lines(p)
        for j in range(len(lines) - k + 1):
            block = tuple(t for _, t in lines[j:j + k])
            if sum(len(t) for t in block) < 120 or all(t.startswith(("from ", "import ")) for t in block):
                continue
            seen[block].append((str(p.relative_to(PKG.parent)), lines[j][0]))
    pairs = set()
    for locs in seen.values():
        if len(locs) > 1:
            # one pair per pair of places; overlapping windows of one long repeat count once
            for a in range(len(locs)):
                for b in range(a + 1, len(locs)):
                    pairs.add((locs[a][0], locs[b][0], locs[a][1] // 20, locs[b][1] // 20))
    return sorted({(a, b) for a, b, *_ in pairs}), len(pairs)


def main(argv):
    files = modules()
    ALL_MODULES.update(modname(p) for p in files)
    graph, big, long_funcs, dotted = {}, [], [], []
    for p in files:
        src = p.read_text()
        tree = ast.parse(src)
        graph[modname(p)] = {m for m in imports(p, tree)}
        n = len(src.splitlines())
        if n > 400:
            big.append((str(p.relative_to(PKG.parent)), n))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > 60:
                    long_funcs.append((f"{p.relative_to(PKG.parent)}:{node.name}", length))
        hits = len(DOTTED.findall(src))
        if hits:
            dotted.append((str(p.relative_to(PKG.parent)), hits))
    names = set(graph)
    graph = {m: {d for d in deps if d in names and d != m} for m, deps in graph.items()}
    cyc = cycles(graph)
    pairs, npairs = repeated_blocks(files)
    res = {"modules_over_400_lines": big, "functions_over_60_lines": long_funcs,
           "import_cycles": cyc, "files_reading_dotted_case_keys": dotted,
           "repeated_block_pairs": npairs, "repeated_block_files": pairs}
    if "--json" in argv:
        print(json.dumps(res, indent=1))
        return 0
    for k, v in res.items():
        if isinstance(v, list):
            print(f"{k}: {len(v)}")
            for x in v:
                print("   ", x)
        else:
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
