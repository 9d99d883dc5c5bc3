#!/usr/bin/env bash
# `make demo`: the pipeline in one command (placekb demo: generate, ingest, learn, query,
# picture), then the Prolog table-setting planner (examples/set_table.pl) on the store the
# demo made. Usage: bash scripts/demo.sh [BUILD_DIR]   (default: build)
# The hand-written sample episodes in examples/episodes ingest with
#   placekb --db FILE ingest examples/episodes
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${1:-build}
case "$BUILD" in /*) ;; *) BUILD="$PWD/$BUILD" ;; esac
DIR="$BUILD/demo"
SWIPL=${PLACEKB_SWIPL:-swipl}

"$BUILD/placekb" demo --dir "$DIR"

echo
echo "6. plan:     a breakfast table for 4 seats, in Prolog (examples/set_table.pl):"
echo "   swipl -p library=prolog -p foreign=$BUILD/lib examples/set_table.pl -- --db $DIR/demo.db --seats 4 --seed 1"
"$SWIPL" -q -p library="$ROOT/prolog" -p foreign="$BUILD/lib" "$ROOT/examples/set_table.pl" -- \
  --db "$DIR/demo.db" --seats 4 --seed 1 | sed 's/^/   /'
