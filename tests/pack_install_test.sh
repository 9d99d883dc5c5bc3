#!/usr/bin/env bash
# Installs placekb as a SWI-Prolog pack, the way a Prolog planner's author does, offline,
# into a temporary package directory, then attaches it and runs a query:
#
#   tests/pack_install_test.sh SOURCE_DIR
#
# 1. The checkout's tracked files (git ls-files; a user's checkout may hold build trees,
#    which pack_install would copy) go to $T/src.
# 2. pack_install('file://$T/src', [package_directory($T/packs), interactive(false)])
#    builds it with CMake (Release, as pack_install does) and installs placekb4pl.so.
#    The build must print no compiler warning.
# 3. A fresh swipl attaches $T/packs, loads library(placekb) from the pack (not from the
#    checkout), ingests the sample episodes into a new store and counts them.
set -euo pipefail
SRC=$(cd "${1:?usage: pack_install_test.sh SOURCE_DIR}" && pwd)
T=$(mktemp -d /tmp/placekb_pack.XXXXXX)
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT

mkdir -p "$T/src" "$T/packs"
if git -C "$SRC" rev-parse --show-toplevel >/dev/null 2>&1; then
  (cd "$SRC" && git ls-files -z --cached --others --exclude-standard |
     xargs -0 cp --parents -t "$T/src" 2>/dev/null || true)
else
  (cd "$SRC" && tar --exclude='./build*' -cf - .) | (cd "$T/src" && tar -xf -)
fi
test -f "$T/src/pack.pl"

# No network: a pack server lookup would fail here (a plain path means a pack *name* to
# SWI-Prolog 9.0.4; the file:// URL is what installs a local directory).
swipl -g "pack_install('file://$T/src', [package_directory('$T/packs'), interactive(false)])" \
      -t halt >"$T/install.log" 2>&1 || {
  echo "FAIL: pack_install exited non-zero"; tail -50 "$T/install.log"; exit 1; }
if grep -n "warning:" "$T/install.log"; then
  echo "FAIL: the pack's build printed compiler warnings (above)"; exit 1
fi
so=$(find "$T/packs/placekb/lib" -name placekb4pl.so | head -1)
test -n "$so" || { echo "FAIL: no lib/<arch>/placekb4pl.so in the installed pack"; tail -30 "$T/install.log"; exit 1; }
echo "installed: ${so#$T/}"

out=$(cd "$T" && swipl -q -g "
  attach_packs('$T/packs', []),
  use_module(library(placekb)),
  module_property(placekb, file(F)), format('module ~w~n', [F]),
  placekb_open('$T/pack.db', [create(true)]),
  placekb_ingest('$T/src/examples/episodes', []),
  aggregate_all(count, ep_inst(_), N), format('episodes ~w~n', [N]),
  placekb_close" -t halt 2>&1) || { echo "FAIL: query through the pack: $out"; exit 1; }
echo "$out"
echo "$out" | grep -q "module $T/packs/placekb/prolog/placekb.pl" ||
  { echo "FAIL: library(placekb) was not loaded from the installed pack"; exit 1; }
echo "$out" | grep -q "^episodes 3$" || { echo "FAIL: expected 3 episodes"; exit 1; }
echo "pack install: ok"
