#!/usr/bin/env bash
# Writes the hard generated worlds (u-traps, corridors with dead ends, dense
# clutter, 3 x 3 rooms; see bench/peers/hard.h) with their lower bounds, runs
# `mdle run CASE --runs 2 --json` on each and summarises with hard_report.py.
# Slow (one to two hours with 2 jobs); not part of the unit tests.
#   bench/peers/hard.sh [--out DIR] [--jobs N] [--timeout S] [--per-family N]
#                       [--enclosed N] [--only REGEX] [--no-build] [--no-run]
#                       [-- extra `mdle run` flags, e.g. --set planner.strategy=X]
# Binaries: $MDLE_PEERS_BUILD/bin/{mdle,mdle_hard} (default build-peers/), or
# MDLE=... MDLE_HARD=... to name them. Output (never committed): DIR (default
# $MDLE_PEERS_BUILD/hard) holds worlds/ (cases, <name>.bound.json,
# manifest.json), runs/ (<name>.json without trajectories, .err, .rc) and
# summary.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${MDLE_PEERS_BUILD:-$ROOT/build-peers}
OUT= JOBS=2 TIMEOUT=120 PER_FAMILY=30 ENCLOSED=3 ONLY= BUILD_IT=1 RUN=1
EXTRA=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --out) OUT=$2; shift ;;
    --jobs) JOBS=$2; shift ;;
    --timeout) TIMEOUT=$2; shift ;;
    --per-family) PER_FAMILY=$2; shift ;;
    --enclosed) ENCLOSED=$2; shift ;;
    --only) ONLY=$2; shift ;;
    --no-build) BUILD_IT=0 ;;
    --no-run) RUN=0 ;;
    --) shift; EXTRA=("$@"); break ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) echo "hard.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
OUT=${OUT:-$BUILD/hard}
MDLE=${MDLE:-$BUILD/bin/mdle}
MDLE_HARD=${MDLE_HARD:-$BUILD/bin/mdle_hard}

if [[ $BUILD_IT == 1 ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DMDLE_BUILD_PEERS=ON \
        -DMDLE_BUILD_TESTS=OFF -DMDLE_BUILD_BENCH=ON >/dev/null
  cmake --build "$BUILD" -j2 --target mdle_cli mdle_hard
fi

WORLDS=$OUT/worlds RUNS=$OUT/runs
mkdir -p "$WORLDS" "$RUNS"
"$MDLE_HARD" --write-hard "$WORLDS" --per-family "$PER_FAMILY" --enclosed "$ENCLOSED"

# One case: the JSON figures without the (long) trajectories, stderr, and
# "exit-code wall-seconds" (124: killed by the timeout).
run_one() {
  local c=$1 name
  name=$(basename "$c" .json)
  local t0=$SECONDS rc=0
  timeout "$TIMEOUT" "$MDLE" run "$c" --runs 2 --json "${EXTRA[@]}" >"$RUNS/$name.raw" 2>"$RUNS/$name.err" || rc=$?
  python3 - "$RUNS/$name.raw" "$RUNS/$name.json" <<'PY' || true
import json, sys
try:
    j = json.load(open(sys.argv[1]))
    j.pop("trajectory", None)
    for run in j.get("runs", []):
        run.pop("trajectory", None)
    json.dump(j, open(sys.argv[2], "w"), indent=1)
except Exception:
    pass
PY
  rm -f "$RUNS/$name.raw"
  echo "$rc $((SECONDS - t0))" >"$RUNS/$name.rc"
  echo "[hard.sh] $name: exit $rc, $((SECONDS - t0)) s" >&2
}

if [[ $RUN == 1 ]]; then
  mapfile -t CASES < <(python3 -c 'import json,sys; [print(w["case"]) for w in json.load(open(sys.argv[1]))["worlds"]]' \
                       "$WORLDS/manifest.json")
  running=0
  for f in "${CASES[@]}"; do
    [[ -n $ONLY && ! $f =~ $ONLY ]] && continue
    rm -f "$RUNS/${f%.json}".{json,err,rc}
    run_one "$WORLDS/$f" &
    running=$((running + 1))
    if (( running >= JOBS )); then
      wait -n || true
      running=$((running - 1))
    fi
  done
  wait || true
fi

CMD="bench/peers/hard.sh --jobs $JOBS --timeout $TIMEOUT --per-family $PER_FAMILY --enclosed $ENCLOSED"
[[ -n $ONLY ]] && CMD+=" --only '$ONLY'"
[[ ${#EXTRA[@]} -gt 0 ]] && CMD+=" -- ${EXTRA[*]}"
python3 "$ROOT/bench/peers/hard_report.py" --worlds "$WORLDS" --runs "$RUNS" --command "$CMD" \
        --json "$OUT/summary.json" | tee "$OUT/summary.md"
