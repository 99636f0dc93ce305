#!/usr/bin/env python3
"""Checks that the user documentation cites only what the repository has.

For README.md and docs/*.md (or the files given): every relative Markdown link must name an
existing file or folder (its #anchor is not checked), and every repository path cited in the text
(a word starting with one of the repository's top-level folders, e.g. src/control/av_mpc.cpp,
tools/report.py, tests/golden/, or a source file by its layer, e.g. control/queue_estimate.h)
must exist, and every Markdown document cited by name (PLANNER.md, spec/VIL.md) must be in
the repository (beside the page, at the root, in docs/ or docs/spec/). Shell-style patterns are expanded: `src/control/av_mpc.*`
and `src/core/scenario.{h,cpp}` must match at least one file each. Paths with a placeholder
(`<case>`, `DIR`, `...`) are checked up to the placeholder. Build products (build/...) and
absolute paths are not cited paths.

Usage: tools/check-docs.py [--root DIR] [FILE.md ...]
Prints `<file>:<line>: <path>: <problem>` per finding; exit status 1 if there is one.
"""

import argparse
import glob
import os
import re
import sys

# Top-level folders whose paths the docs cite. build/ and runs/ are outputs, not sources.
# net/ is left out: run directories have a net/ of their own (net/tls_record.add.xml).
CITED_ROOTS = ("src", "tools", "tests", "docs", "scenarios", "idl", "python", "ros2", "cmake")
TOP_FILES = ("README.md", "CHANGELOG.md", "CITATION.cff", "LICENSE", "CMakeLists.txt", "CMakePresets.json")

LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
# A cited path: a top-level folder, a slash, then path characters (globs and braces included).
CITED = re.compile(r"(?<![\w./$~-])((?:%s)/[\w./*{},<>+-]*)" % "|".join(CITED_ROOTS))
# A file cited relative to src/ by its layer (control/queue_estimate.{h,cpp}): the last part has a dot.
LAYERS = ("core", "planner", "control", "sim", "bridge", "reference", "experiment", "vil", "app")
LAYER_FILE = re.compile(r"(?<![\w./$~:-])((?:%s)/[\w/*{},+-]*\.[\w.*{},+-]+)" % "|".join(LAYERS))
# A Markdown document cited by name or path (not inside a URL): must be in the repository, relative
# to the page, the root, docs/ or docs/spec/.
MD_NAME = re.compile(r"(?<![\w./$~:/-])([\w][\w./-]*\.md)\b(?![\w/])")
# Documents the program writes (not sources): the sweep's report.
OUTPUT_DOCUMENTS = {"report/report.md", "report.md"}
PLACEHOLDER = re.compile(r"<|>|\.\.\.|\bDIR\b|\bN\b")


def expand_braces(pattern):
    m = re.search(r"\{([^{}]*)\}", pattern)
    if not m:
        return [pattern]
    out = []
    for alt in m.group(1).split(","):
        out += expand_braces(pattern[: m.start()] + alt + pattern[m.end():])
    return out


def exists(root, path):
    """True if `path` (relative to root, may hold * ? and {a,b}) names at least one entry."""
    for p in expand_braces(path):
        full = os.path.join(root, p)
        if any(c in p for c in "*?["):
            if glob.glob(full):
                continue
            return False
        if not os.path.exists(full):
            return False
    return True


def clean_cited(path):
    """The checkable part of a cited path: up to a placeholder, without trailing punctuation."""
    m = PLACEHOLDER.search(path)
    if m:
        path = path[: m.start()]
        path = path[: path.rfind("/") + 1] if "/" in path else ""
    path = path.rstrip(".,;:")
    while path.endswith(")") and path.count("(") < path.count(")"):
        path = path[:-1]
    if path.count("{") != path.count("}"):  # a brace group cut off by the line end or a placeholder
        path = path[: path.find("{")]
        path = path[: path.rfind("/") + 1]
    return path


def check_file(root, md_path):
    problems = []
    rel_md = os.path.relpath(md_path, root)
    md_dir = os.path.dirname(md_path)
    in_fence = False
    with open(md_path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for lineno, line in enumerate(lines, 1):
        if line.lstrip().startswith("```"):
            in_fence = not in_fence
        if not in_fence:
            for m in LINK.finditer(line):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                    continue  # http:, https:, mailto:, an anchor in the same page
                target = target.split("#", 1)[0]
                if target.startswith("/"):
                    problems.append((rel_md, lineno, target, "absolute link (use a path relative to the page)"))
                    continue
                resolved = os.path.normpath(os.path.join(md_dir, target))
                if not os.path.exists(resolved):
                    problems.append((rel_md, lineno, target, "link target does not exist"))
        for m in CITED.finditer(line):
            path = clean_cited(m.group(1))
            if path and not exists(root, path):
                problems.append((rel_md, lineno, path, "cited path does not exist in the repository"))
        for m in MD_NAME.finditer(LINK.sub(" ", line)):  # STYLE.md, shared/spec/PLANNER.md
            name = m.group(1)
            if name in OUTPUT_DOCUMENTS:
                continue
            bases = [md_dir, root, os.path.join(root, "docs"), os.path.join(root, "docs", "spec")]
            if not any(os.path.isfile(os.path.join(b, name)) for b in bases):
                problems.append((rel_md, lineno, name, "cited document is not in the repository"))
        for m in LAYER_FILE.finditer(line):  # control/queue_estimate.h: a file of src/control
            path = clean_cited(m.group(1))
            if path and not exists(os.path.join(root, "src"), path):
                problems.append((rel_md, lineno, path, "cited source file does not exist under src/"))
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("files", nargs="*")
    a = ap.parse_args(argv)
    root = os.path.abspath(a.root)
    files = a.files or [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md")))
    problems = []
    for f in files:
        if not os.path.isfile(f):
            problems.append((f, 0, f, "no such file"))
            continue
        problems += check_file(root, os.path.abspath(f))
    for rel, lineno, path, why in problems:
        print(f"{rel}:{lineno}: {path}: {why}", file=sys.stderr)
    if problems:
        print(f"check-docs: {len(problems)} problem(s) in {len(files)} file(s)", file=sys.stderr)
        return 1
    print(f"check-docs: {len(files)} file(s), every link and cited path exists")
    return 0


if __name__ == "__main__":
    sys.exit(main())
