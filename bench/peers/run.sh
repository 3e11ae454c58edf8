#!/usr/bin/env bash
# Builds mdle and mdle_peers in build-peers/, runs the comparison with OMPL
# and the scaling study, and regenerates docs/PEERS.md, docs/peers/*.svg and
# docs/peers/*.log. Slow (minutes); not part of the unit tests.
#   bench/peers/run.sh [--smoke] [--generate N] [--budgets 1,5] [--ompl-runs K]
#                      [--seed S] [--no-scaling] [--no-build]
# --smoke: 2 worlds, 0.2 s budgets, quick scaling; writes to build-peers/smoke/
# instead of docs/.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${MDLE_PEERS_BUILD:-$ROOT/build-peers}
SMOKE=0 N=20 BUDGETS=1,5 RUNS=1 SEED=1 SCALING=1 BUILD_IT=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --smoke) SMOKE=1 ;;
    --generate) N=$2; shift ;;
    --budgets) BUDGETS=$2; shift ;;
    --ompl-runs) RUNS=$2; shift ;;
    --seed) SEED=$2; shift ;;
    --no-scaling) SCALING=0 ;;
    --no-build) BUILD_IT=0 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

if [[ $BUILD_IT == 1 ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_PEERS=ON \
        -DMDLE_BUILD_TESTS=OFF -DMDLE_BUILD_BENCH=ON >/dev/null
  cmake --build "$BUILD" -j2 --target mdle_cli mdle_peers
fi
MDLE=$BUILD/bin/mdle
PEERS=$BUILD/bin/mdle_peers
"$PEERS" --self-test

# The bundled cases: every mdle-case/1 under cases/.
mapfile -t CASES < <(grep -rl '"mdle-case/1"' "$ROOT/cases" --include='*.json' | sort)
if [[ $SMOKE == 1 ]]; then
  OUT=$BUILD/smoke
  CASES=("${CASES[@]:0:1}")
  N=1 BUDGETS=0.2 RUNS=1
  DOC=$OUT/PEERS.md SVG=$OUT/peers LOGS=$OUT/logs
else
  OUT=$BUILD/peers
  DOC=$ROOT/docs/PEERS.md SVG=$ROOT/docs/peers LOGS=$ROOT/docs/peers
  rm -f "$LOGS"/*.log
fi
mkdir -p "$OUT" "$SVG" "$LOGS"
"$PEERS" "${CASES[@]}" --generate "$N" --seed "$SEED" --budgets "$BUDGETS" --ompl-runs "$RUNS" \
         --mdle "$MDLE" --out "$OUT" --logs "$LOGS" || echo "run.sh: mdle_peers reported paths below the bound" >&2

SCALING_JSON=$OUT/scaling.json
if [[ $SCALING == 1 ]]; then
  QUICK=()
  [[ $SMOKE == 1 ]] && QUICK=(--quick)
  python3 "$ROOT/bench/scaling/scaling.py" --mdle "$MDLE" --work "$OUT/scaling" --out "$SCALING_JSON" "${QUICK[@]}"
fi
python3 "$ROOT/bench/peers/report.py" --results "$OUT/results.json" --scaling "$SCALING_JSON" \
        --doc "$DOC" --svg-dir "$SVG" \
        --command "bench/peers/run.sh$([[ $SMOKE == 1 ]] && echo ' --smoke') --generate $N --budgets $BUDGETS --seed $SEED"
echo "run.sh: wrote $DOC"
