"""The .deb's Depends cover what its Python files import (issue 24 item 7: report.py imports scipy and
numpy, which the package did not depend on; the package test passed only because the test machine had
them). Every module imported by an installed Python file (the tools installed to share/ecovil/tools by
cmake/install.cmake, and the ecovil Python package) must be the standard library, one of the installed
files themselves, or a Debian package listed in CPACK_DEBIAN_PACKAGE_DEPENDS; an import inside
try/except ImportError (optional) may be in CPACK_DEBIAN_PACKAGE_RECOMMENDS instead."""
import ast
import glob
import os
import re
import sys

SOURCE = os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# import name -> Debian package. A third-party import missing here fails the test: add its package
# here and to the Depends (or Recommends, when optional) in cmake/install.cmake.
DEBIAN_PACKAGE = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "matplotlib": "python3-matplotlib",
    "pandas": "python3-pandas",
    "yaml": "python3-yaml",
}


def cmake_text():
    with open(os.path.join(SOURCE, "cmake", "install.cmake")) as f:
        return f.read()


def package_list(var):
    m = re.search(var + r'\s+"([^"]*)"', cmake_text())
    assert m, f"cmake/install.cmake: {var} not found"
    return {p.strip().split()[0] for p in m.group(1).split(",") if p.strip()}


def installed_python_files():
    files = []
    for m in re.finditer(r"install\(FILES([^)]*)DESTINATION\s+\$\{CMAKE_INSTALL_DATADIR\}/ecovil/tools\)",
                         cmake_text()):
        files += [os.path.join(SOURCE, f) for f in m.group(1).split() if f.endswith(".py")]
    files += glob.glob(os.path.join(SOURCE, "python", "ecovil", "*.py"))
    assert any(f.endswith("report.py") for f in files), files
    return files


def imports(path):
    """(top-level module, optional) of every absolute import in the file."""
    tree = ast.parse(open(path).read(), path)
    optional = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(
                isinstance(h.type, ast.Name) and h.type.id in ("ImportError", "ModuleNotFoundError")
                for h in node.handlers):
            for inner in node.body:
                for n in ast.walk(inner):
                    optional.add(id(n))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name.split(".")[0], id(node) in optional) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.module.split(".")[0], id(node) in optional))
    return out


def test_every_import_of_an_installed_python_file_is_a_dependency():
    depends, recommends = package_list("CPACK_DEBIAN_PACKAGE_DEPENDS"), package_list("CPACK_DEBIAN_PACKAGE_RECOMMENDS")
    files = installed_python_files()
    local = {os.path.splitext(os.path.basename(f))[0] for f in files} | {"ecovil"}
    problems = []
    for path in files:
        for module, optional in imports(path):
            if module in sys.stdlib_module_names or module in local:
                continue
            pkg = DEBIAN_PACKAGE.get(module)
            rel = os.path.relpath(path, SOURCE)
            if pkg is None:
                problems.append(f"{rel}: import {module}: no Debian package known (add it to DEBIAN_PACKAGE in "
                                f"{os.path.relpath(__file__, SOURCE)} and to cmake/install.cmake)")
            elif pkg not in depends and not (optional and pkg in recommends):
                problems.append(f"{rel}: import {module}: {pkg} is not in CPACK_DEBIAN_PACKAGE_DEPENDS"
                                + (" or RECOMMENDS" if optional else ""))
    assert not problems, "\n".join(problems)


def test_the_check_sees_report_pys_scientific_imports():
    report = next(f for f in installed_python_files() if f.endswith("report.py"))
    assert {"numpy", "scipy", "matplotlib"} <= {m for m, _ in imports(report)}
