#!/usr/bin/env bash
# Installs the Debian packages FlowCalib needs (only those missing), configures and builds.
# Idempotent; quick when everything is present. Usage: scripts/setup.sh [--tests] [--fuzz] [--no-build]
# --tests adds what only the tests need: Slurm and munge, for the one-node cluster test;
# Python 3 with YAML, for the strict reading of every file a run writes; pytest, for the
# Python module's tests; pandas, for its DataFrame of predictions. --fuzz adds clang
# and its libFuzzer and sanitizer runtimes (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
with_tests=false; with_fuzz=false; build=true
for arg in "$@"; do
  case $arg in
    --tests) with_tests=true ;;
    --fuzz) with_fuzz=true ;;
    --no-build) build=false ;;
    *) echo "setup: unknown option '$arg' (--tests, --fuzz, --no-build)" >&2; exit 2 ;;
  esac
done

packages=(cmake ninja-build g++ libeigen3-dev libpcl-dev libboost-dev
          libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfccp-dev libnanoflann-dev libsimdjson-dev libcairo2-dev pkg-config catch2
          libopenblas-dev libceres-dev pybind11-dev python3-dev python3-numpy)
$with_tests && packages+=(slurm-wlm munge python3 python3-yaml python3-pytest python3-pandas python3-jsonschema dpkg-dev)
$with_fuzz && packages+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

$build || exit 0
cmake --preset release >/dev/null
cmake --build --preset release
