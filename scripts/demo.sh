#!/usr/bin/env bash
# `make demo` (interim): ingest the sample episodes in examples/episodes into a fresh
# temporary store and print what it holds. Usage: scripts/demo.sh BUILD_DIR
set -euo pipefail
build="${1:-build}"
here="$(cd "$(dirname "$0")/.." && pwd)"
exe="$build/placekb"
[[ -x "$exe" ]] || exe="$here/$build/placekb"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
db="$tmp/demo.db"
echo "== placekb ingest examples/episodes"
"$exe" ingest "$here/examples/episodes" --db "$db"
echo
echo "== placekb stats"
"$exe" stats --db "$db"
echo
echo "== first pose samples of Cup_80jZ (placekb poses --csv)"
"$exe" poses --db "$db" --episode breakfast_1 --entity Cup_80jZ --csv >"$tmp/poses.csv"
head -n 6 "$tmp/poses.csv"
