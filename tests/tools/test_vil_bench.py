"""tools/vil_bench.sh shows the server's log when the server fails (a stand-in build directory
whose `ecovil` exits with an error, whose stand-in car waits to be stopped)."""
import os
import stat
import subprocess

SOURCE = os.path.abspath(os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")))


def executable(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR)


def test_a_failing_server_prints_its_log_tail_and_status(tmp_path):
    build = tmp_path / "build"
    executable(str(build / "src/app/ecovil"),
               "#!/bin/sh\necho 'serve: starting'\necho 'error: domain 219: cannot create participant' >&2\nexit 7\n")
    executable(str(build / "tools/standin/ecovil_standin"), "#!/bin/sh\necho 'standin: waiting'\nexec sleep 30\n")
    r = subprocess.run(["bash", os.path.join(SOURCE, "tools", "vil_bench.sh"), str(build), "1"],
                       capture_output=True, text=True, timeout=25)
    assert r.returncode == 7, r.stdout + r.stderr
    assert "ecovil serve failed at 10 Hz (exit status 7)" in r.stderr
    assert "error: domain 219: cannot create participant" in r.stderr
