"""tools/slurm_sweep.sh's usage text (issue 24 item 9: --help printed lines of the script itself)."""
import os
import subprocess

SOURCE = os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SOURCE, "tools", "slurm_sweep.sh")


def test_help_prints_a_usage_text_and_exits_0():
    r = subprocess.run(["bash", SCRIPT, "--help"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: tools/slurm_sweep.sh MATRIX.yaml --out DIR")
    for option in ("--tasks N", "--cpus-per-task C", "--wait", "--ecovil PATH", "-h, --help"):
        assert option in r.stdout, option
    for script_line in ("set -euo", "usage()", "$0", "#!", "| sed", "exit \"", "shift"):
        assert script_line not in r.stdout, script_line


def test_a_usage_error_names_the_problem_on_stderr_with_exit_2():
    r = subprocess.run(["bash", SCRIPT, "--bogus"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert r.stdout == ""
    assert r.stderr.startswith("slurm_sweep: unknown option --bogus\nusage:")
