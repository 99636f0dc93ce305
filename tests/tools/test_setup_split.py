"""The set-up split (issue 23): tools/setup.sh installs what building and running need, --test
adds the test-only packages; tools/run-default.sh builds every program a user runs."""
import os
import re
import subprocess

SOURCE = os.path.abspath(os.environ.get("ECOVIL_SOURCE_DIR",
                                        os.path.join(os.path.dirname(__file__), "..", "..")))
SETUP = os.path.join(SOURCE, "tools", "setup.sh")
RUN_DEFAULT = os.path.join(SOURCE, "tools", "run-default.sh")

# Packages only the test suite needs: none of them may be in the runtime list.
TEST_ONLY = {"slurm-wlm", "munge", "clang-14", "libfuzzer-14-dev", "xvfb", "shellcheck",
             "clang-format-14", "clang-tidy-14", "googletest", "libgtest-dev", "libgmock-dev",
             "libbenchmark-dev", "python3-pytest"}
# What configuring and building ecovil, the stand-in and the Python module need.
BUILD_NEEDS = {"cmake", "build-essential", "sumo", "cyclonedds-dev", "coinor-libipopt-dev",
               "libeigen3-dev", "libyaml-cpp-dev", "nlohmann-json3-dev", "libcli11-dev",
               "python3-dev", "pybind11-dev", "python3-numpy"}


def bash_array(script, name):
    """The elements of a bash array as bash itself parses the script's definition."""
    # A one-line array ends on its own line (the range would run to the script's end and eval it).
    code = (f'eval "$(sed -n -e "/^{name}=(.*)/{{p;q}}" -e "/^{name}=(/,/^)/p" "$1")"; '
            f'printf "%s\\n" "${{{name}[@]}}"')
    r = subprocess.run(["bash", "-c", code, "x", script], capture_output=True, text=True,
                       timeout=30, check=True)
    return [line for line in r.stdout.splitlines() if line]


def test_the_runtime_list_has_no_test_only_package():
    runtime = set(bash_array(SETUP, "RUNTIME_PACKAGES"))
    test = set(bash_array(SETUP, "TEST_PACKAGES"))
    assert runtime and test
    assert not runtime & TEST_ONLY, f"test-only packages in the runtime list: {runtime & TEST_ONLY}"
    assert TEST_ONLY <= test, f"test-only packages missing from TEST_PACKAGES: {TEST_ONLY - test}"
    assert BUILD_NEEDS <= runtime, f"build needs missing from RUNTIME_PACKAGES: {BUILD_NEEDS - runtime}"
    assert not runtime & test


def fake_tools(tmp_path):
    """dpkg-query that says nothing is installed and an `id` of an ordinary user: setup.sh then
    lists what it would install and stops before apt-get."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(parents=True)
    (bin_dir / "dpkg-query").write_text("#!/bin/sh\nexit 1\n")
    (bin_dir / "id").write_text("#!/bin/sh\necho 1000\n")
    for f in bin_dir.iterdir():
        f.chmod(0o755)
    return dict(os.environ, PATH=f"{bin_dir}:{os.environ['PATH']}")


def would_install(tmp_path, *args):
    r = subprocess.run(["bash", SETUP, *args], capture_output=True, text=True, timeout=30,
                       env=fake_tools(tmp_path))
    assert r.returncode == 1, r.stderr
    m = re.search(r"setup: need root to install: (.*)", r.stderr)
    assert m, r.stderr
    return set(m.group(1).split())


def test_setup_installs_the_test_only_packages_only_with_test(tmp_path):
    plain = would_install(tmp_path / "a")
    with_test = would_install(tmp_path / "b", "--test")
    assert plain == set(bash_array(SETUP, "RUNTIME_PACKAGES"))
    assert not plain & TEST_ONLY
    assert with_test == plain | set(bash_array(SETUP, "TEST_PACKAGES"))


def test_setup_refuses_an_unknown_argument():
    r = subprocess.run(["bash", SETUP, "--tests"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "unknown argument '--tests'" in r.stderr


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def test_run_default_builds_every_program_a_user_runs_without_test_packages():
    targets = set(bash_array(RUN_DEFAULT, "TARGETS"))
    assert {"ecovil", "ecovil_standin", "_ecovil"} <= targets
    text = read(RUN_DEFAULT)
    assert re.search(r'--target "\$\{TARGETS\[@\]\}"', text)
    assert re.search(r"^bash tools/setup.sh$", text, re.M)  # runtime packages only
    assert "-DECOVIL_BUILD_TESTS=OFF" in text  # GoogleTest / Benchmark are not installed
    # The target names are those CMake defines.
    assert re.search(r"add_executable\(ecovil ", read(os.path.join(SOURCE, "src/app/CMakeLists.txt")))
    assert "add_executable(ecovil_standin " in read(os.path.join(SOURCE, "tools/standin/CMakeLists.txt"))
    assert "pybind11_add_module(_ecovil " in read(os.path.join(SOURCE, "python/CMakeLists.txt"))


def test_the_test_command_installs_the_test_only_packages():
    assert re.search(r"^bash tools/setup.sh --test\b", read(os.path.join(SOURCE, "tools/test.sh")), re.M)
