#!/usr/bin/env bash
# Builds mdle with AddressSanitizer and UndefinedBehaviorSanitizer (gcc,
# -O1 with line tables) and runs the whole CTest suite; any report fails it.
#   scripts/run-sanitizers.sh            # every test
#   MDLE_SANITIZE_TESTS='automata|cli' scripts/run-sanitizers.sh   # a ctest -R subset
# Build dir: $MDLE_ASAN_BUILD_DIR (default build-asan). Uses ccache if present.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh
build=${MDLE_ASAN_BUILD_DIR:-build-asan}
jobs=${MDLE_JOBS:-2}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DMDLE_SANITIZE=ON -DMDLE_BUILD_TESTS=ON -DMDLE_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$jobs"
built=$(date +%s)
# Third-party libraries (Ipopt's MUMPS, MPFR's caches) keep allocations for
# the process lifetime; only leaks through mdle's own frames count.
supp="$build/lsan.supp"
printf 'leak:libipopt\nleak:libcoinmumps\nleak:libgfortran\nleak:libmpfr\nleak:libgmp\n' >"$supp"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export LSAN_OPTIONS=suppressions=$(pwd)/$supp
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
filter=()
if [ -n "${MDLE_SANITIZE_TESTS:-}" ]; then filter=(-R "$MDLE_SANITIZE_TESTS"); fi
# The 10,000-plan soundness test takes over 10 min under ASan: here it runs
# its first 600 plans (all 10,000 run in the Release suite); other large
# random tests run MDLE_TEST_SCALE of their trials (all in Release).
export MDLE_ADVERSARIAL_PLANS=${MDLE_ADVERSARIAL_PLANS:-600}
export MDLE_TEST_SCALE=${MDLE_TEST_SCALE:-0.3}
if [ -n "${MDLE_SANITIZE_EXCLUDE:-}" ]; then filter+=(-E "$MDLE_SANITIZE_EXCLUDE"); fi
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 1800 "${filter[@]}"
done_at=$(date +%s)
echo "sanitizers clean: build $((built - start)) s, tests $((done_at - built)) s"
