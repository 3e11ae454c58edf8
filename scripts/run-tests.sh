#!/usr/bin/env bash
# Installs, builds and runs every test: the GoogleTest suites through CTest,
# then `cmake --install` and a consumer project using find_package(mdle).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh
build=${MDLE_BUILD_DIR:-build-test}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_TESTS=ON -DMDLE_BUILD_BENCH=ON
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2 --timeout 900
# Install into a scratch prefix and build a consumer against it.
prefix=$(mktemp -d)
cmake --install "$build" --prefix "$prefix" >/dev/null
cmake -S tests/consumer -B "$build/consumer" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$build/consumer" -j2 >/dev/null
"$build/consumer/consumer"
rm -rf "$prefix"
echo "all tests passed"
