#!/usr/bin/env bash
# Runs each libFuzzer target for SECONDS: scripts/fuzz.sh [SECONDS=20] [TARGET...]
#
# Configures and builds build-fuzz with clang (-DPLACEKB_FUZZ=ON; ASan + UBSan +
# coverage on the parser libraries, see fuzz/CMakeLists.txt), then runs every target
# (event_json rawdata event_owl csv, or the ones named), one process each, on a scratch copy of
# its seed corpus fuzz/corpus/<target>/ plus, when present, the real logs and CSV in
# ../shared/data (the repository's corpus is not modified; set
# FUZZ_KEEP_CORPUS=1 to merge new inputs back). Crashes are written to
# build-fuzz/crashes/<target>/ and the script exits non-zero; keep such an input as a
# regression case in tests/data/fuzz-regressions/<target>/.
# Prints one line per target: executions, exec/s, coverage, new corpus size.
# FUZZ_RUNS=N stops each target after exactly N executions instead (a long run:
# FUZZ_RUNS=10000000 scripts/fuzz.sh 0 csv); FUZZ_MAX_LEN caps the input size (65536);
# FUZZ_TIMEOUT is the per-input limit in wall seconds (10). FUZZ_FORK=N runs N worker
# processes on the shared corpus (libFuzzer's -fork; FUZZ_RUNS then counts the executions
# of all workers together and is checked between jobs, so a run ends a little past it),
# with timeouts and out-of-memory inputs still fatal.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-20}"
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(event_json rawdata event_owl csv)
build="${FUZZ_BUILD:-build-fuzz}"

cmake -S . -B "$build" -DPLACEKB_FUZZ=ON -DPLACEKB_WERROR=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j "${JOBS:-2}" --target "${targets[@]/%/_fuzz}" >/dev/null

limit="-max_total_time=$secs"
[[ -z "${FUZZ_RUNS:-}" ]] || limit="-runs=$FUZZ_RUNS"
fork=()
[[ -z "${FUZZ_FORK:-}" ]] || fork=(-fork="$FUZZ_FORK" -ignore_timeouts=0 -ignore_ooms=0)

# Leaks inside raptor2 that we cannot fix (each explained there) are suppressed.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}"

status=0
for t in "${targets[@]}"; do
  work="$build/fuzz-work/$t"
  crashes="$build/crashes/$t"
  rm -rf "$work"
  mkdir -p "$work" "$crashes"
  cp -r "fuzz/corpus/$t/." "$work/"
  # The real inputs in ../shared/data join the scratch corpus when present (they are
  # never copied into the repository).
  shared="${PLACEKB_SHARED_DATA:-../shared/data}"
  if [[ $t == event_owl ]] && compgen -G "$shared/robcog/*.owl" >/dev/null; then
    cp "$shared"/robcog/*.owl "$work/"
  fi
  if [[ $t == event_owl ]] && compgen -G "$shared/usemlog/*_ED.owl" >/dev/null; then
    cp "$shared"/usemlog/*_ED.owl "$work/"  # USemLog's form (SPEC §12)
  fi
  if [[ $t == csv && -f "$shared/thesis_placements.csv" ]]; then
    cp "$shared/thesis_placements.csv" "$work/"
  fi
  # Regression inputs run first: a fixed crash must stay fixed.
  if compgen -G "tests/data/fuzz-regressions/$t/*" >/dev/null; then
    "$build/fuzz/${t}_fuzz" -runs=0 tests/data/fuzz-regressions/"$t"/* >"$build/$t.regress.log" 2>&1 ||
      { echo "$t: a regression input fails again (see $build/$t.regress.log)"; status=1; }
  fi
  log="$build/$t.fuzz.log"
  set +e
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" \
    "$build/fuzz/${t}_fuzz" $limit "${fork[@]}" -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 \
    -max_len="${FUZZ_MAX_LEN:-65536}" -print_final_stats=1 -artifact_prefix="$crashes/" "$work" >"$log" 2>&1
  rc=$?
  set -e
  if [[ -n "${FUZZ_FORK:-}" ]]; then
    # The workers' own stats are per job; the parent's status lines count all of them.
    execs="$(awk '/^#[0-9]+: cov:/ {n = substr($1, 2, length($1) - 2)}
                  /^INFO: fuzzed for [0-9]+ iterations/ {n = $4} END {print n}' "$log")"
    rate="$(awk '/^#[0-9]+: cov:/ {for (i = 1; i < NF; i++) if ($i == "exec/s") r = $(i + 1)} END {print r}' "$log")"
    cov="$(awk '/^#[0-9]+: cov:/ {c = $3} END {print c}' "$log")"
  else
    execs="$(awk '/stat::number_of_executed_units/ {print $2}' "$log" | tail -n1)"
    rate="$(awk '/stat::average_exec_per_sec/ {print $2}' "$log" | tail -n1)"
    cov="$(grep -o 'cov: [0-9]*' "$log" | tail -n1 | awk '{print $2}')"
  fi
  corp="$(find "$work" -type f | wc -l)"
  printf '%-11s %10s execs %7s exec/s  cov %6s  corpus %5s  %s\n' "$t" "${execs:-?}" "${rate:-?}" \
    "${cov:-?}" "$corp" "$([[ $rc -eq 0 ]] && echo ok || echo "FAILED (rc $rc, see $log)")"
  [[ $rc -eq 0 ]] || status=1
  if [[ "${FUZZ_KEEP_CORPUS:-0}" == 1 ]]; then
    "$build/fuzz/${t}_fuzz" -merge=1 "fuzz/corpus/$t" "$work" >/dev/null 2>&1 || true
  fi
done
exit $status
