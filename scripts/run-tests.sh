#!/usr/bin/env bash
# Installs, builds and runs every test: the GoogleTest suites and the Python
# package's pytest suites through CTest, then `cmake --install`, a consumer
# project using find_package(mdle) and `import mdle` from the install,
# then the suite under ASan + UBSan (scripts/run-sanitizers.sh) and each
# libFuzzer target for 30 s (scripts/fuzz.sh). MDLE_QUICK=1 stops after the
# first part (for a quick check while developing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh
build=${MDLE_BUILD_DIR:-build-test}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_TESTS=ON -DMDLE_BUILD_BENCH=ON \
  -DMDLE_BUILD_PYTHON=ON -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2 --timeout 900
# Install into a scratch prefix and build a consumer against it.
prefix=$(mktemp -d)
cmake --install "$build" --prefix "$prefix" >/dev/null
# The built-in models' declarations ship with the install (docs/LANGUAGE.md).
test -f "$prefix/share/mdle/models/unicycle.mdle"
test -f "$prefix/share/mdle/models/examples/trailer.mdle"
# The installed command runs from the scratch prefix (relative RPATH).
"$prefix/bin/mdle" --version >/dev/null
"$prefix/bin/mdle" exec cases/plans/square.mdle --json >/dev/null
cmake -S tests/consumer -B "$build/consumer" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$build/consumer" -j2 >/dev/null
"$build/consumer/consumer"
# The Python package lands in Debian's dist-packages layout and imports from there.
PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
  'import mdle, mdle.campaign; assert mdle.load_program("'"$PWD"'/cases/plans/square.mdle").execute().length == 8'
test -f "$prefix/lib/python3/dist-packages/mdle/__init__.pyi"
rm -rf "$prefix"
echo "release suite and install passed"
if [ "${MDLE_QUICK:-0}" = 1 ]; then echo "MDLE_QUICK=1: sanitizers and fuzzers skipped"; exit 0; fi
# The whole suite again under AddressSanitizer and UndefinedBehaviorSanitizer.
bash scripts/run-sanitizers.sh
# Every libFuzzer target for 30 s, seeded from tests/fuzz/corpus/ and cases/.
bash scripts/fuzz.sh 30
echo "all tests passed"
