#!/usr/bin/env bash
# Installs every Debian package ecovil needs. Idempotent; run as root on Debian 12.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git ninja-build
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  sumo sumo-tools
  libeigen3-dev
  coinor-libipopt-dev
  cyclonedds-dev cyclonedds-tools
  libddsc0debian openssl  # DDS Security plugins (/usr/lib/<arch>/libddsc0debian), tools/vil-security.sh
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libexpat1-dev  # expat: reading users' SUMO networks
  python3 python3-matplotlib python3-scipy
  python3-dev python3-pybind11 pybind11-dev python3-pytest python3-pandas
  slurm-wlm munge
  clang-14 libfuzzer-14-dev
  clang-format-14 clang-tidy-14  # tools/check-format.sh (CI), tools/check-tidy.sh
  shellcheck                # tools/check-shell.sh (tools/test.sh)
  xvfb                      # sumo-gui live-view test (tests/gui) under a virtual display
)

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
