#!/usr/bin/env bash
# tools/tidy.sh [BUILD] - static analysis: clang-tidy (the checks of .clang-tidy) over every
# library header on its own (the header-check units) and the simulator's sources, in parallel
# on the cores; prints the findings and exits 1 if there is any (docs/reliability.md, "Static
# analysis"). BUILD (default build-tidy) is configured here, with compile_commands.json; nothing
# is compiled. About 3 minutes on the 2-core machine of bench/README.md. Needs clang-tidy-14.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$repo/build-tidy}
tidy=$(command -v clang-tidy-14 || command -v clang-tidy || true)
if [ -z "$tidy" ]; then
  echo "tools/tidy.sh: clang-tidy not found (apt-get install -y clang-tidy-14)" >&2
  exit 2
fi
cmake -S "$repo" -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DETOPT_BUILD_BENCH=OFF \
  -DETOPT_HEADER_CHECK=ON >/dev/null
# -std=c++17: g++ 12 compiles C++17 by default, so CMake writes no -std flag, and clang 14's
# default is C++14. --config-file: the header-check units live in the build folder, where
# clang-tidy would not find the repository's .clang-tidy by itself.
files=$(python3 -c '
import json, sys
for e in json.load(open(sys.argv[1])):
    f = e["file"]
    if "/apps/etopt_sim/" in f or "/header_check/" in f:
        print(f)' "$build/compile_commands.json" | sort)
if [ -z "$files" ]; then
  echo "tools/tidy.sh: no header-check or simulator sources in $build/compile_commands.json" >&2
  exit 2
fi
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
# clang-tidy exits 0 on warnings (they are counted below) and non-zero when it cannot check a
# file (a compile error, a bad configuration): then its messages are shown and this fails.
status=0
printf '%s\n' "$files" | xargs -P "$(nproc)" -n 1 "$tidy" -p "$build" --quiet \
  --config-file="$repo/.clang-tidy" --extra-arg=-std=c++17 >"$out" 2>"$err" || status=$?
findings=$(grep -cE '(warning|error): ' "$out" || true)
if [ "$status" -ne 0 ] || [ "$findings" -gt 0 ]; then
  cat "$out"
  [ "$status" -eq 0 ] || grep -v ' warnings\? generated\.$' "$err" >&2 || true
  echo "tools/tidy.sh: $findings finding(s), clang-tidy status $status" >&2
  exit 1
fi
echo "tools/tidy.sh: no findings ($(printf '%s\n' "$files" | wc -l) files)"
