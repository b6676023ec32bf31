#!/usr/bin/env python3
"""Checks every #include "..." in src/ against the stage graph src/CMakeLists.txt writes:

    tests/layout_test.py build/layout.json

A file may include headers of its own stage (its folder and <stage>/detail/), the public headers
(the stage folder itself, not detail/) of the stages its stage depends on, and shaders/. A public
header may not include a private one: what another stage sees must stand on public headers alone.
Exit status 1 with one line per violation."""
import json
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "src")
SHADERS = os.path.join(ROOT, "shaders")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
SOURCE = (".h", ".hpp", ".cpp", ".cc")


def stage_of(path):
    """(stage, private) for a file under src/<stage>/, private when under its detail/."""
    parts = os.path.relpath(path, SRC).split(os.sep)
    return parts[0], len(parts) > 2 and parts[1] == "detail"


def resolve(name, including, stage, graph):
    """Where a quoted include is found, in the compiler's order: the including file's folder, then
    the include path of its stage (own folders, then the public folders of its dependencies)."""
    candidates = [os.path.join(os.path.dirname(including), name),
                  os.path.join(SRC, stage, name), os.path.join(SRC, stage, "detail", name)]
    candidates += [os.path.join(SRC, dep, name) for dep in graph[stage]]
    candidates.append(os.path.join(SHADERS, name))
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    return None


def all_headers():
    """Every header under src/ by file name, to say which stage a header that was not found is from."""
    found = {}
    for folder, _, files in os.walk(SRC):
        for f in files:
            if f.endswith(SOURCE[:2]):
                found.setdefault(f, []).append(os.path.join(folder, f))
    return found


def check(graph):
    problems = []
    headers = all_headers()
    for folder, _, files in os.walk(SRC):
        for f in sorted(files):
            if not f.endswith(SOURCE):
                continue
            path = os.path.join(folder, f)
            stage, private = stage_of(path)
            if stage not in graph:
                if os.path.dirname(path) != SRC:
                    problems.append(f"{os.path.relpath(path, ROOT)}: in no stage (src/CMakeLists.txt names {sorted(graph)})")
                continue
            public_header = f.endswith(SOURCE[:2]) and not private
            with open(path, encoding="utf-8") as text:
                includes = INCLUDE.findall(text.read())
            for name in includes:
                target = resolve(name, path, stage, graph)
                where = os.path.relpath(path, ROOT)
                if target is None:
                    others = [os.path.relpath(h, ROOT) for h in headers.get(os.path.basename(name), [])]
                    hint = f" ({', '.join(others)}: a stage {stage} may not use)" if others else ""
                    problems.append(f'{where}: #include "{name}" is not on stage {stage}\'s path{hint}')
                    continue
                if not target.startswith(SRC + os.sep):
                    continue  # shaders/
                other, other_private = stage_of(target)
                if other != stage and other not in graph[stage]:
                    problems.append(f'{where}: #include "{name}" reaches stage {other}, which {stage} does not depend on')
                elif other != stage and other_private:
                    problems.append(f'{where}: #include "{name}" is a private header of stage {other}')
                elif public_header and other_private:
                    problems.append(f'{where}: a public header includes the private "{name}"')
    return problems


def acyclic(graph):
    state = {}

    def visit(stage, trail):
        if state.get(stage) == 1:
            return trail + [stage]
        if state.get(stage) == 2:
            return None
        state[stage] = 1
        for dep in graph[stage]:
            cycle = visit(dep, trail + [stage])
            if cycle:
                return cycle
        state[stage] = 2
        return None

    for s in graph:
        cycle = visit(s, [])
        if cycle:
            return cycle
    return None


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    with open(sys.argv[1]) as f:
        graph = json.load(f)
    cycle = acyclic(graph)
    problems = check(graph)
    if cycle:
        problems.append("the stage graph has a cycle: " + " → ".join(cycle))
    for p in problems:
        print(p)
    counted = sum(1 for _ in graph)
    print(f"{counted} stages, {len(problems)} layout violations")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
