#!/usr/bin/env python3
"""Checks that the layers of src/ include only downwards.

The layers and their order are read from the "Layout" block of README.md (its `src/<layer>` lines,
lowest first: core, planner, control, sim, bridge, reference, experiment, vil, app). A file of a
layer may include headers of its own layer and of layers listed before it, never of a layer
listed after it; a layer described as "(core + libsumo only)" includes only the layers named there.
The math layers (core, planner, control) build and test alone: they include no
SUMO, DDS or Ipopt header.

Usage: tools/check-layering.py [--root DIR]
Prints `<file>:<line>: <problem>` per finding; exit status 1 if there is one.
"""

import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
# Third-party headers the math layers must not see (SUMO, Cyclone DDS, Ipopt).
FOREIGN = re.compile(r"^(libsumo/|utils/|microsim/|dds/|ddsc/|ddsrt/|Ip[A-Z]\w*\.hpp$|coin/|coin-or/)")
MATH_LAYERS = ("core", "planner", "control")


def read_layers(readme):
    """The `src/<layer>` lines of the README's Layout code block, in order, and for a layer whose
    description says "(X, Y ... only)" the layers named there (what it may include besides itself)."""
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    m = re.search(r"^## Layout\s*\n+```[^\n]*\n(.*?)^```", text, re.S | re.M)
    if not m:
        raise SystemExit(f"{readme}: Layout: no code block after '## Layout' listing src/<layer> lines")
    entries = re.findall(r"^src/(\w+)\s+(.*(?:\n[ \t]+.*)*)", m.group(1), re.M)
    if not entries:
        raise SystemExit(f"{readme}: Layout: no src/<layer> lines")
    layers = [name for name, _ in entries]
    only = {}
    for name, description in entries:
        stated = re.search(r"\(([^()]*?)\bonly\b[^()]*\)", description)
        if stated:
            only[name] = [w for w in re.findall(r"\w+", stated.group(1)) if w in layers]
    return layers, only


def check(root):
    layers, only = read_layers(os.path.join(root, "README.md"))
    rank = {name: i for i, name in enumerate(layers)}
    problems = []
    src = os.path.join(root, "src")
    present = sorted(d for d in os.listdir(src) if os.path.isdir(os.path.join(src, d)))
    for d in present:
        if d not in rank:
            problems.append(f"src/{d}: layer not listed in README.md's Layout (so its place is not stated)")
    for layer in layers:
        top = os.path.join(src, layer)
        if not os.path.isdir(top):
            problems.append(f"README.md: Layout: src/{layer} does not exist")
            continue
        for dirpath, _, files in os.walk(top):
            for name in sorted(files):
                if not name.endswith((".h", ".hpp", ".cpp", ".cc", ".in")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        kind, header = m.groups()
                        target = header.split("/", 1)[0] if "/" in header else None
                        if kind == '"' and target in rank and rank[target] > rank[layer]:
                            problems.append(
                                f"{rel}:{lineno}: includes \"{header}\": layer {target} is above {layer} "
                                f"(README.md Layout: {' < '.join(layers)})")
                        elif (kind == '"' and target in rank and target != layer and layer in only
                              and target not in only[layer]):
                            problems.append(
                                f"{rel}:{lineno}: includes \"{header}\": README.md's Layout says {layer} "
                                f"uses only {', '.join(only[layer]) or 'no other layer'}")
                        if layer in MATH_LAYERS and FOREIGN.match(header):
                            problems.append(
                                f"{rel}:{lineno}: includes {header}: the {layer} layer includes no SUMO, "
                                f"DDS or Ipopt header")
    return layers, problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    a = ap.parse_args(argv)
    layers, problems = check(os.path.abspath(a.root))
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"check-layering: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    print(f"check-layering: {' < '.join(layers)}: every include points down")
    return 0


if __name__ == "__main__":
    sys.exit(main())
