"""The static checks of tools/test.sh: each passes on the repository and fails on a bad input."""
import os
import shutil
import subprocess
import sys

import pytest

SOURCE = os.path.abspath(os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")))
TOOLS = os.path.join(SOURCE, "tools")

LAYOUT = """# x

## Layout

```
src/core        lowest
src/planner     planner
src/sim         adapter (core + libsumo only)
```
"""


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True, timeout=60)


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def test_docs_of_the_repository_pass():
    r = run(sys.executable, os.path.join(TOOLS, "check-docs.py"), "--root", SOURCE)
    assert r.returncode == 0, r.stderr


def test_docs_check_names_a_broken_link_and_missing_cited_paths(tmp_path):
    root = tmp_path
    write(str(root / "README.md"), "[docs](docs/README.md) and [ok](docs/a.md#anchor)\n")
    write(str(root / "src/core/scenario.h"), "")
    write(str(root / "docs/README.md"),
          "[gone](gone.md), [web](https://example.org/x.md)\n"
          "`src/core/scenario.{h,cpp}` and src/core/scenario.h and `tools/nothing.py`\n"
          "Continues `shared/spec/PLANNER.md`; see STYLE.md; control/queue_estimate.h\n"
          "```\nsrc/app/inside_a_fence.cpp\n```\n")
    write(str(root / "docs/a.md"), "fine: `src/core/scenario.h`, `tests/golden/<case>/summary.json` (placeholder)\n")
    (root / "tests/golden").mkdir(parents=True)
    r = run(sys.executable, os.path.join(TOOLS, "check-docs.py"), "--root", str(root))
    assert r.returncode == 1
    err = r.stderr
    assert "docs/README.md:1: gone.md: link target does not exist" in err
    assert "docs/README.md:2: src/core/scenario.{h,cpp}: cited path does not exist" in err  # no .cpp
    assert "docs/README.md:2: tools/nothing.py: cited path does not exist" in err
    assert "shared/spec/PLANNER.md: cited document is not in the repository" in err
    assert "STYLE.md: cited document is not in the repository" in err
    assert "control/queue_estimate.h: cited source file does not exist under src/" in err
    assert "inside_a_fence.cpp" in err  # cited paths are checked in code blocks too
    assert "example.org" not in err and "docs/a.md" not in err
    assert "src/core/scenario.h: cited" not in err


def test_layering_of_the_repository_passes():
    r = run(sys.executable, os.path.join(TOOLS, "check-layering.py"), "--root", SOURCE)
    assert r.returncode == 0, r.stderr


def test_layering_check_names_an_upward_include_and_a_sumo_header_in_the_math(tmp_path):
    write(str(tmp_path / "README.md"), LAYOUT)
    write(str(tmp_path / "src/core/a.h"), '#include "core/b.h"\n')
    write(str(tmp_path / "src/planner/p.cpp"), '#include "core/a.h"\n#include <cmath>\n')
    write(str(tmp_path / "src/sim/s.cpp"), '#include "core/a.h"\n#include <libsumo/libsumo.h>\n')
    r = run(sys.executable, os.path.join(TOOLS, "check-layering.py"), "--root", str(tmp_path))
    assert r.returncode == 0, r.stderr  # downwards only, SUMO outside the math: fine
    write(str(tmp_path / "src/core/a.h"), '#include "core/b.h"\n\n  #  include "sim/s.h"\n')
    write(str(tmp_path / "src/planner/p.cpp"), '#include "core/a.h"\n#include <libsumo/libsumo.h>\n')
    r = run(sys.executable, os.path.join(TOOLS, "check-layering.py"), "--root", str(tmp_path))
    assert r.returncode == 1
    assert 'src/core/a.h:3: includes "sim/s.h": layer sim is above core' in r.stderr
    assert "src/planner/p.cpp:2: includes libsumo/libsumo.h" in r.stderr
    write(str(tmp_path / "src/core/a.h"), '#include "core/b.h"\n')
    write(str(tmp_path / "src/planner/p.cpp"), '#include "core/a.h"\n')
    write(str(tmp_path / "src/sim/s.cpp"), '#include "core/a.h"\n#include "planner/p.h"\n')
    r = run(sys.executable, os.path.join(TOOLS, "check-layering.py"), "--root", str(tmp_path))
    assert r.returncode == 1  # downwards, but the Layout says sim uses core only
    assert 'src/sim/s.cpp:2: includes "planner/p.h": README.md\'s Layout says sim uses only core' in r.stderr
    write(str(tmp_path / "src/vil/v.cpp"), "")
    r = run(sys.executable, os.path.join(TOOLS, "check-layering.py"), "--root", str(tmp_path))
    assert "src/vil: layer not listed in README.md's Layout" in r.stderr


@pytest.mark.skipif(shutil.which("shellcheck") is None, reason="shellcheck not installed (tools/setup.sh)")
def test_shellcheck_passes_on_tools_and_fails_on_a_bad_script(tmp_path):
    r = run("bash", os.path.join(TOOLS, "check-shell.sh"))
    assert r.returncode == 0, r.stdout + r.stderr
    bad = tmp_path / "bad.sh"
    bad.write_text('#!/usr/bin/env bash\ncd "$1"\nrm -rf "$dir"/*\n')
    r = run("bash", os.path.join(TOOLS, "check-shell.sh"), str(bad))
    assert r.returncode == 1
    assert "SC2164" in r.stdout and "SC2115" in r.stdout
