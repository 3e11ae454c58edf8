#!/usr/bin/env bash
# Builds mdle and mdle_peers in build-peers/, runs the comparison with OMPL
# (bundled, generated and hard generated worlds; every mdle variant: each
# planner.free_disk rule with each planner.strategy mdle accepts) and the
# scaling study, and regenerates docs/PEERS.md, docs/peers/*.svg and
# docs/peers/*.log. Slow (about 20 minutes on 2 cores); not part of the unit tests.
#   bench/peers/run.sh [--smoke] [--generate N] [--hard N] [--hard-enclosed N]
#                      [--budgets 1,5] [--ompl-runs K] [--seed S] [--jobs J]
#                      [--strategies a,b] [--no-scaling] [--no-build]
# --smoke: 1 bundled (u_trap), 1 generated, 1 hard world per family and 1 enclosed per
# family, 0.2 s budgets, quick scaling; writes to build-peers/smoke/ instead
# of docs/. Binaries: $MDLE_PEERS_BUILD/bin (default build-peers/).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${MDLE_PEERS_BUILD:-$ROOT/build-peers}
SMOKE=0 N=20 HARD=10 ENCLOSED=2 BUDGETS=1,5 RUNS=1 SEED=1 JOBS=2 SCALING=1 BUILD_IT=1
STRATEGIES=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --smoke) SMOKE=1 ;;
    --generate) N=$2; shift ;;
    --hard) HARD=$2; shift ;;
    --hard-enclosed) ENCLOSED=$2; shift ;;
    --budgets) BUDGETS=$2; shift ;;
    --ompl-runs) RUNS=$2; shift ;;
    --seed) SEED=$2; shift ;;
    --jobs) JOBS=$2; shift ;;
    --strategies) STRATEGIES=(--strategies "$2"); shift ;;
    --no-scaling) SCALING=0 ;;
    --no-build) BUILD_IT=0 ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
T0=$SECONDS

if [[ $BUILD_IT == 1 ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_PEERS=ON \
        -DMDLE_BUILD_TESTS=OFF -DMDLE_BUILD_BENCH=ON >/dev/null
  cmake --build "$BUILD" -j2 --target mdle_cli mdle_peers
fi
MDLE=$BUILD/bin/mdle
PEERS=$BUILD/bin/mdle_peers
"$PEERS" --self-test
# What mdle was built from (the working tree: say when it had uncommitted changes).
REVISION=$(git -C "$ROOT" log -1 --format='commit %h (%cs)' 2>/dev/null || echo 'an unknown tree')
DIRTY=$(git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null | awk '{print $2}' |
        cut -d/ -f1 | sort -u | sed 's|$|/|' | paste -sd, - | sed 's/,/, /g')
[[ -n $DIRTY ]] && REVISION+=" plus uncommitted changes in $DIRTY"

# The bundled cases: every mdle-case/1 under cases/.
mapfile -t CASES < <(grep -rl '"mdle-case/1"' "$ROOT/cases" --include='*.json' | sort)
SMOKE_FLAG=()
if [[ $SMOKE == 1 ]]; then
  OUT=$BUILD/smoke
  CASES=("$ROOT/cases/u_trap.json")
  N=1 HARD=1 ENCLOSED=1 BUDGETS=0.2 RUNS=1
  DOC=$OUT/PEERS.md SVG=$OUT/peers LOGS=$OUT/logs
  SMOKE_FLAG=(--smoke)
else
  OUT=$BUILD/peers
  DOC=$ROOT/docs/PEERS.md SVG=$ROOT/docs/peers LOGS=$ROOT/docs/peers
fi
rm -rf "$OUT/mdle" "$OUT/cases"
mkdir -p "$OUT" "$SVG" "$LOGS"
rm -f "$LOGS"/*.log
"$PEERS" "${CASES[@]}" --generate "$N" --seed "$SEED" --hard "$HARD" --hard-enclosed "$ENCLOSED" \
         --budgets "$BUDGETS" --ompl-runs "$RUNS" --jobs "$JOBS" "${STRATEGIES[@]}" \
         --mdle "$MDLE" --out "$OUT" --logs "$LOGS" || echo "run.sh: mdle_peers reported paths below the bound" >&2

SCALING_JSON=$OUT/scaling.json
if [[ $SCALING == 1 ]]; then
  QUICK=()
  [[ $SMOKE == 1 ]] && QUICK=(--quick)
  python3 "$ROOT/bench/scaling/scaling.py" --mdle "$MDLE" --work "$OUT/scaling" --out "$SCALING_JSON" "${QUICK[@]}"
fi
# (No `CMD=$(... && ...)`: under set -e a failing substitution ends the script.)
if [[ $SMOKE == 1 ]]; then
  CMD="bench/peers/run.sh --smoke"
else
  CMD="bench/peers/run.sh --generate $N --hard $HARD --hard-enclosed $ENCLOSED --budgets $BUDGETS --seed $SEED"
fi
if [[ ${#STRATEGIES[@]} -gt 0 ]]; then CMD+=" ${STRATEGIES[*]}"; fi
python3 "$ROOT/bench/peers/report.py" --results "$OUT/results.json" --scaling "$SCALING_JSON" \
        --doc "$DOC" --svg-dir "$SVG" --command "$CMD" --revision "$REVISION" "${SMOKE_FLAG[@]}" \
        --wall-minutes "$(( (SECONDS - T0) / 60 ))"
echo "run.sh: wrote $DOC ($(( SECONDS - T0 )) s)"
