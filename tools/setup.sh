#!/usr/bin/env bash
# Installs the Debian packages ecovil needs. Idempotent; run as root on Debian 12.
#   bash tools/setup.sh          what building and running need (tools/run-default.sh)
#   bash tools/setup.sh --test   also the test-only packages (tools/test.sh): GoogleTest, Google
#                                Benchmark, pytest, clang-format/clang-tidy, shellcheck, the local
#                                Slurm cluster, clang-14 + libFuzzer (sanitizer job), Xvfb
# tests/tools/test_setup_split.py parses the two lists below: keep one package (or a few) per
# line, inside the parentheses.
set -euo pipefail

# Building and running: ecovil, the stand-in car, the Python module, the plots and the report.
RUNTIME_PACKAGES=(
  build-essential cmake pkg-config git ninja-build
  sumo sumo-tools
  libeigen3-dev
  coinor-libipopt-dev
  cyclonedds-dev cyclonedds-tools
  libddsc0debian openssl  # DDS Security plugins (/usr/lib/<arch>/libddsc0debian), tools/vil-security.sh
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libexpat1-dev  # expat: reading users' SUMO networks
  python3 python3-matplotlib python3-scipy python3-numpy
  python3-dev python3-pybind11 pybind11-dev python3-pandas  # the Python module (pandas: DataFrames)
)

# Only the test suite (tools/test.sh) needs these.
TEST_PACKAGES=(
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  python3-pytest
  slurm-wlm munge           # tests/slurm: a real single-node Slurm cluster
  clang-14 libfuzzer-14-dev  # the asan preset and the fuzz targets
  clang-format-14 clang-tidy-14  # tools/check-format.sh (CI), tools/check-tidy.sh
  shellcheck                # tools/check-shell.sh (tools/test.sh)
  xvfb                      # sumo-gui live-view test (tests/gui) under a virtual display
)

want_test=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test=1 ;;
    -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup: unknown argument '$arg' (known: --test)" >&2; exit 2 ;;
  esac
done

PACKAGES=("${RUNTIME_PACKAGES[@]}")
if [ "$want_test" = 1 ]; then
  PACKAGES+=("${TEST_PACKAGES[@]}")
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: need root to install: ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi
