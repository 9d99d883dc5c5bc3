#!/usr/bin/env bash
# Prolog-side figures of library(placekb): obj_type/2 and u_occurs/4 enumeration rates
# and actor_pose/4 time per call on an episode with 1M pose samples.
#   bench/prolog.sh [BUILD_DIR]      (default: build)
# Needs BUILD_DIR/lib/placekb4pl.so and BUILD_DIR/bench/query_bench (Google Benchmark).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(dirname "$here")"
build="$(cd "${1:-$src/build}" && pwd)"
store="$(mktemp -d)/prolog_bench.db"
trap 'rm -rf "$(dirname "$store")"' EXIT

echo "building the bench store (10 x 10,000 events and entities, 1M pose samples)..." >&2
"$build/bench/query_bench" --make-store "$store"
swipl -q -p library="$src/prolog" -p foreign="$build/lib" "$here/prolog_bench.pl" "$store"
