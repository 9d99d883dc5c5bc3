#!/usr/bin/env bash
# p50/p99 latency of placement_costmap/3 from swipl on the thesis data.
#   bench/costmap.sh [BUILD_DIR]      (default: build)
# Needs BUILD_DIR/placekb and BUILD_DIR/lib/placekb4pl.so, and the thesis CSV
# ($PLACEKB_THESIS_CSV, else ../shared/data/thesis_placements.csv).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(dirname "$here")"
build="$(cd "${1:-$src/build}" && pwd)"
csv="${PLACEKB_THESIS_CSV:-$src/../shared/data/thesis_placements.csv}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
store="$dir/costmap_bench.db"
"$build/placekb" --db "$store" import-csv "$csv" >/dev/null
"$build/placekb" --db "$store" learn >/dev/null
"$build/placekb" --db "$store" surface set KITCHEN IslandArea --x -0.9175 --y 1.7925 \
  --sx 0.805 --sy 2.455 >/dev/null
swipl -q -p library="$src/prolog" -p foreign="$build/lib" "$here/costmap.pl" "$store"
