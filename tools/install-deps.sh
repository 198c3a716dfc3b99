#!/usr/bin/env bash
# Installs everything etopt needs to build, test and plot, from Debian's packages.
set -euo pipefail
packages=(
  g++ cmake make git
  clang-14 libclang-rt-14-dev  # the sanitizer pass of .ci/run and the fuzz target (fuzz/)
  libeigen3-dev libboost-dev
  libyaml-cpp-dev libmuparser-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  valgrind  # the bench label's cachegrind checks (bench/work_scaling.sh, bench/cache_misses.sh)
  python3 python3-matplotlib python3-yaml
)
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${packages[@]}"
