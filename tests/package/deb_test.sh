#!/usr/bin/env bash
# Builds the .deb (cpack), unpacks it with dpkg-deb -x into an empty directory outside the build
# and source trees, and uses it from there: `ecovil --version` (data dir under the unpacked
# prefix), `ecovil run` with its time-space plot (plot script from the unpacked share/ecovil),
# the Python module, and find_package(ecovil) from a consumer project.
# Usage: deb_test.sh <build dir> <source dir>
set -euo pipefail
build="$1"
src="$2"
work="$(mktemp -d /tmp/ecovil-deb-test.XXXXXX)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

t0=$(date +%s)
(cd "$build" && cpack -G DEB -B "$work/pkg" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
deb=$(ls "$work"/pkg/ecovil_*.deb)
echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1)), built in $(( $(date +%s) - t0 )) s"
info=$(dpkg-deb -I "$deb")
grep -q "Depends: sumo" <<< "$info" || fail "no Depends on sumo"
root="$work/root"
mkdir "$root"
dpkg-deb -x "$deb" "$root"
prefix="$root/usr"
for f in bin/ecovil bin/ecovil_standin share/ecovil/tools/plot_timespace.py share/ecovil/tools/report.py \
         share/ecovil/tools/slurm_sweep.sh share/ecovil/scenarios/synthetic.yaml \
         share/ecovil/ros2/ecovil_msgs/msg/EgoState.msg lib/cmake/ecovil/ecovilConfig.cmake \
         include/ecovil/planner/planner.h share/doc/ecovil/LICENSE; do
  [ -e "$prefix/$f" ] || fail "$f missing from the package"
done
ls "$prefix"/lib/python3/dist-packages/ecovil/_ecovil*.so > /dev/null || fail "python module missing"
for f in __init__.pyi _ecovil.pyi py.typed; do  # type stubs and the PEP 561 marker
  [ -e "$prefix/lib/python3/dist-packages/ecovil/$f" ] || fail "ecovil/$f missing from the package"
done

# The unpacked binary, run from an empty directory: scripts come from the unpacked prefix.
cd "$work"
version=$("$prefix/bin/ecovil" --version)
echo "$version"
echo "$version" | head -1 | grep -Eq '^ecovil [0-9]+\.[0-9]+\.[0-9]+ \(git [0-9a-f]{12}(, dirty)?\)$' \
  || fail "--version first line: $(echo "$version" | head -1)"
echo "$version" | grep -qx "data dir $prefix/share/ecovil" || fail "data dir is not the unpacked prefix"
"$prefix/bin/ecovil" run "$prefix/share/ecovil/scenarios/synthetic.yaml" --out "$work/run" --ego-controller cav \
  > "$work/run.log" 2>&1 || { cat "$work/run.log"; fail "ecovil run"; }
[ -s "$work/run/summary.json" ] || fail "no summary.json"
[ -s "$work/run/timespace.png" ] || { cat "$work/run/plot.log" 2>/dev/null; fail "no time-space plot"; }
grep -q "OK" "$work/run/summary.txt" || fail "integrity line not OK"

# The unpacked Python module.
PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 - "$prefix" <<'PY' || fail "python module"
import os, sys
import ecovil
prefix = sys.argv[1]
assert ecovil.__file__.startswith(prefix), ecovil.__file__
assert ecovil.data_dir() == os.path.join(prefix, "share/ecovil"), ecovil.data_dir()
p = ecovil.plan([dict(position_m=300, cycle_s=90, green_onset_s=57, green_s=46, amber_s=5)],
                dict(t_s=0, s_m=0, v_mps=0), stop_sign_m=600)
assert p["usable"], p
assert issubclass(ecovil.ConfigError, RuntimeError)
print("python module from the package: plan", p["status"], "t_enter_s", [round(t, 2) for t in p["t_enter_s"]])
PY

# find_package(ecovil) from the unpacked prefix.
cmake -S "$src/tests/package/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "consumer configure"; }
cmake --build "$work/consumer" >> "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "consumer build"; }
"$work/consumer/consumer" | grep -q '^usable ' || fail "consumer did not plan"
echo "deb test: ok ($(( $(date +%s) - t0 )) s)"
