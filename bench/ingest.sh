#!/usr/bin/env bash
# Ingest throughput and memory: bench/ingest.sh BUILD_DIR [MEGABYTES=1024]
#
# Generates a RawData stream of MEGABYTES (legacy form, one frame per line) with its event
# log, runs `placekb ingest` under /usr/bin/time -v (pinned to one core with --jobs 1, then
# --jobs 2 unpinned), and compares pose samples/s with a raw SQLite loop that inserts the
# same number of rows through one prepared INSERT, one row per sample, in one transaction.
#
# Rates are given per wall-clock second and per CPU second (user + sys): on a shared
# machine the wall clock mostly measures the neighbours, the CPU time measures the code.
set -euo pipefail
build="${1:-build}"
mb="${2:-1024}"
exe="$build/placekb"
bench="$build/bench/ingest_bench"
[[ -x "$exe" && -x "$bench" ]] || { echo "build placekb and ingest_bench first" >&2; exit 2; }
tmp="$(mktemp -d "${TMPDIR:-/tmp}/placekb_bench.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

echo "generating ${mb} MB of RawData in $tmp ..."
samples="$("$bench" gen "$tmp/data" "$mb")"
size="$(stat -c %s "$tmp/data/RawData_bench.json")"
echo "RawData: $size bytes, $samples pose samples"

run() {  # tag, label, then the command
  local tag="$1" label="$2"; shift 2
  rm -f "$tmp"/kb.db*
  /usr/bin/time -v "$@" >"$tmp/out.txt" 2>"$tmp/time.txt" || {
    cat "$tmp/out.txt" "$tmp/time.txt" >&2; exit 1; }
  local wall user sys rss
  wall="$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$tmp/time.txt" |
    awk -F: '{ if (NF == 3) print $1*3600 + $2*60 + $3; else print $1*60 + $2 }')"
  user="$(awk -F': ' '/User time/ {print $2}' "$tmp/time.txt")"
  sys="$(awk -F': ' '/System time/ {print $2}' "$tmp/time.txt")"
  rss="$(awk -F': ' '/Maximum resident set size/ {print $2}' "$tmp/time.txt")"
  awk -v n="$samples" -v w="$wall" -v u="$user" -v s="$sys" -v r="$rss" -v l="$label" 'BEGIN {
    printf "%s: %.2f s wall, %.2f s CPU; %.0f samples/s wall, %.0f samples/CPU-s; peak RSS %.1f MB\n",
           l, w, u + s, n / w, n / (u + s), r / 1024 }'
  awk -v n="$samples" -v w="$wall" -v u="$user" -v s="$sys" 'BEGIN {
    printf "%.0f %.0f\n", n / w, n / (u + s) }' >"$tmp/rate_$tag"
}

run one "placekb ingest --jobs 1, pinned to one core" \
  taskset -c 0 "$exe" ingest "$tmp/data" --db "$tmp/kb.db" --jobs 1
run two "placekb ingest --jobs 2 (parser thread + writer)" \
  "$exe" ingest "$tmp/data" --db "$tmp/kb.db" --jobs 2
echo "store size after ingest: $(( $(stat -c %s "$tmp/kb.db") / 1024 / 1024 )) MB"
rm -f "$tmp"/kb.db*

read -r raw_wall raw_cpu < <(taskset -c 0 "$bench" raw "$samples" "$tmp/raw.db")
rm -f "$tmp"/raw.db*
read -r idx_wall idx_cpu < <(taskset -c 0 "$bench" raw "$samples" "$tmp/raw.db" indexed)
rm -f "$tmp"/raw.db*
echo "raw insert loop (one prepared INSERT, one row per sample): $raw_wall rows/s wall, $raw_cpu rows/CPU-s"
echo "raw insert loop with an (entity, t) index:                $idx_wall rows/s wall, $idx_cpu rows/CPU-s"
read -r our_wall our_cpu <"$tmp/rate_one"
awk -v a="$our_wall" -v b="$raw_wall" -v c="$our_cpu" -v d="$raw_cpu" -v e="$idx_cpu" 'BEGIN {
  printf "ratio placekb / raw loop: %.2f (wall), %.2f (CPU); vs the indexed raw loop: %.2f (CPU)\n",
         a / b, c / d, c / e }'
