#!/usr/bin/python3
"""Checks the house's one rule from the include lines: core/'s folders are stages,
each including only its own folder and those below it (docs/architecture.md), core/
includes nothing of cli/ or python/, and no two files include each other in a loop; and
that docs/architecture.md names every source file of core/ and cli/ in its folder's section.
Run: /usr/bin/python3 tests/check_layers.py [ROOT]"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
# Lowest first: a folder may include only itself and the folders before it.
LAYERS = ["util", "lighting", "output", "scene", "config", "render", "jobs"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def sources(folder):
    for dirpath, _, names in os.walk(os.path.join(ROOT, folder)):
        for name in sorted(names):
            if name.endswith((".h", ".cpp")):
                yield os.path.relpath(os.path.join(dirpath, name), ROOT)


def files_missing_from_the_architecture():
    """docs/architecture.md has a section per folder (### `core/render/`) naming each of its
    files (`plan.*`, `kernels.cpp`): a source file it does not name is a problem."""
    text = open(os.path.join(ROOT, "docs", "architecture.md"), encoding="utf-8").read()
    sections = {}
    for m in re.finditer(r"^### `([a-z/]+)/`[^\n]*\n(.*?)(?=^### |^## |\Z)", text, re.M | re.S):
        sections[m.group(1)] = m.group(2)
    problems = []
    for folder in ["core/" + layer for layer in LAYERS] + ["cli"]:
        section = sections.get(folder)
        if section is None:
            problems.append(f"docs/architecture.md: no section for {folder}/")
            continue
        for path in sources(folder):
            name = os.path.basename(path)
            stem = name.rsplit(".", 1)[0]
            if f"`{name}`" not in section and f"`{stem}.*`" not in section:
                problems.append(f"docs/architecture.md: {path} is not named in the section of {folder}/")
    return problems


def main():
    problems = []
    graph = {}
    for path in sources("core"):
        parts = path.split(os.sep)
        if len(parts) != 3 or parts[1] not in LAYERS:
            problems.append(f"{path}: core/'s sources live in one of its stage folders ({', '.join(LAYERS)})")
            continue
        rank = LAYERS.index(parts[1])
        text = open(os.path.join(ROOT, path), encoding="utf-8").read()
        graph[path] = []
        for line_no, target in ((text.count("\n", 0, m.start()) + 1, m.group(1)) for m in INCLUDE.finditer(text)):
            if not target.startswith("core/"):
                if target.split("/")[0] in ("cli", "python", "tests", "bench"):
                    problems.append(f"{path}:{line_no}: includes {target}: core/ knows nothing of its front ends")
                continue
            if not os.path.exists(os.path.join(ROOT, target)):
                problems.append(f"{path}:{line_no}: includes {target}, which does not exist")
                continue
            graph[path].append(target)
            folder = target.split("/")[1]
            if folder in LAYERS and LAYERS.index(folder) > rank:
                problems.append(f"{path}:{line_no}: includes {target}: {parts[1]}/ is below {folder}/ "
                                f"(order, lowest first: {' < '.join(LAYERS)})")
    # Include cycles, by depth-first search (headers and sources alike).
    state = {}

    def visit(node, stack):
        state[node] = "open"
        stack.append(node)
        for nxt in graph.get(node, []):
            if state.get(nxt) == "open":
                problems.append("include cycle: " + " -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    problems += files_missing_from_the_architecture()
    if problems:
        print("\n".join(problems), file=sys.stderr)
        print(f"layers: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    edges = sum(len(v) for v in graph.values())
    print(f"layers: {len(graph)} files of core/, {edges} includes, each into its own folder or one below; no cycle")
    return 0


sys.exit(main())
