#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for
# SECONDS (default 30), seeded from tests/fuzz/corpus/ and cases/.
# A crash leaves its input in build-fuzz/crashes/ and fails the script.
#   scripts/fuzz.sh [SECONDS] [TARGET...]    e.g. scripts/fuzz.sh 600 fuzz_program
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
bash scripts/packages.sh
if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "ok installed"; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends clang libclang-rt-14-dev
fi
build=${MDLE_FUZZ_BUILD_DIR:-build-fuzz}
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMDLE_FUZZ=ON \
  -DMDLE_BUILD_TESTS=OFF -DMDLE_BUILD_BENCH=OFF >/dev/null
targets=${*:-fuzz_expression fuzz_program fuzz_case fuzz_disks fuzz_cert fuzz_exec_verify fuzz_optimise}
cmake --build "$build" -j2 --target $targets
mkdir -p "$build/crashes"
seed() {  # $1 target -> seed dirs
  case $1 in
    fuzz_expression) echo tests/fuzz/corpus/expression ;;
    fuzz_program|fuzz_exec_verify|fuzz_optimise) echo tests/fuzz/corpus/program cases/plans ;;
    fuzz_case) echo tests/fuzz/corpus/case cases ;;
    fuzz_disks) echo tests/fuzz/corpus/disks ;;
    fuzz_cert) echo tests/fuzz/corpus/cert ;;
  esac
}
status=0
for t in $targets; do
  work="$build/corpus/$t"; mkdir -p "$work"
  dirs=""
  for d in $(seed $t); do
    if [ -d "$d" ]; then
      # cases/ holds subfolders; libFuzzer reads only files at the top of a dir.
      tmp="$build/seed/$t/$(echo $d | tr / _)"; mkdir -p "$tmp"
      find "$d" -maxdepth 2 -type f \( -name '*.json' -o -name '*.mdle' -o -name '*.txt' \) -exec cp {} "$tmp/" \;
      dirs="$dirs $tmp"
    fi
  done
  echo "== $t for ${seconds}s"
  if ! ASAN_OPTIONS=detect_leaks=1 "$build/tests/fuzz/$t" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 \
      -timeout=10 -artifact_prefix="$build/crashes/$t-" "$work" $dirs 2>"$build/$t.log"; then
    echo "!! $t failed; see $build/$t.log and $build/crashes/"; tail -30 "$build/$t.log"; status=1
  fi
done
exit $status
