#!/usr/bin/env bash
# The main job: install, build, and run the reactive planner on the paper's
# Fig. 5/6 scenario twice (the second run learns), writing the report, the
# certificate and the picture to out/paper_fig6/. The Python package is built
# beside the command (PYTHONPATH=build/python; docs/PYTHON.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_TESTS=OFF -DMDLE_BUILD_BENCH=OFF \
  -DMDLE_BUILD_PYTHON=ON -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build build -j2 --target mdle_cli _mdle
status=0
./build/bin/mdle run cases/paper_fig6.json --runs 2 --out out/paper_fig6 || status=$?
echo "report: out/paper_fig6/report.md  certificate: out/paper_fig6/certificate.json  picture: out/paper_fig6/world.svg"
exit $status
