#!/usr/bin/env bash
# placekb against SWI-Prolog semweb with KnowRob's rdf_has-based definitions, on copies
# of the real u_0 OWL log with renamed individuals (bench/knowrob_copies.py) plus the
# four ontologies: 10, 100 and 1000 episodes. Per size: ingest vs rdf_load, and the warm
# median of u_occurs/4 enumeration, the README grasp join, a subclass query
# (obj_type(O, knowrob:'Container') vs rdfs_individual_of/2), a typed u_occurs
# (u_occurs(E, Ev, knowrob:'Action', S, T): subclasses of Action) and the temporal join of
# issue 13, each written as a plain conjunction (bench/knowrob_bench.pl,
# bench/knowrob_semweb.pl). The grasp join also goes through `placekb query` once.
#   bench/knowrob.sh [BUILD_DIR] [SIZES]      (default: build "10 100 1000")
# Prints `knowrob N QUERY placekb S semweb S ratio R` lines.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(dirname "$here")"
build="$(cd "${1:-$src/build}" && pwd)"
sizes="${2:-10 100 1000}"
data="${PLACEKB_SHARED_DATA:-$src/../shared/data}"
log="$data/robcog/u_0_EventData.owl"
onto="$data/knowrob"
[ -f "$log" ] || { echo "SKIPPED: $log is absent"; exit 77; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

for n in $sizes; do
  dir="$tmp/logs$n"
  python3 "$here/knowrob_copies.py" "$log" "$dir" "$n"
  db="$tmp/kb$n.db"
  t0=$(date +%s.%N)
  "$build/placekb" ingest "$onto" "$dir" --db "$db" >/dev/null
  t1=$(date +%s.%N)
  ingest=$(echo "$t1 - $t0" | bc -l)
  pk="$(swipl -q -p library="$src/prolog" -p foreign="$build/lib" "$here/knowrob_bench.pl" "$db")"
  sw="$(swipl -q "$here/knowrob_semweb.pl" "$onto" "$dir")"
  load=$(echo "$sw" | awk '/^load/ {print $3}')
  printf 'knowrob %s ingest placekb %.3f semweb %.3f ratio %.2f\n' "$n" "$ingest" "$load" \
    "$(echo "$load / $ingest" | bc -l)"
  for q in occurs grasp subclass action temporal; do
    a=$(echo "$pk" | awk -v q=$q '$2 == q {print $4, $6}')
    b=$(echo "$sw" | awk -v q=$q '$2 == q {print $4, $6}')
    read -r na ta <<<"$a"; read -r nb tb <<<"$b"
    [ "$na" = "$nb" ] || echo "knowrob $n $q: answers differ: placekb $na semweb $nb" >&2
    printf 'knowrob %s %s answers %s placekb %.6f semweb %.6f ratio %.2f\n' "$n" "$q" "$na" \
      "$ta" "$tb" "$(echo "$tb / $ta" | bc -l)"
  done
  floor=$(echo "$pk" | awk '$2 == "floor" {print $6}')
  printf 'knowrob %s subclass-floor between/3 %.6f semweb-over-floor %.2f\n' "$n" "$floor" \
    "$(echo "$(echo "$sw" | awk '$2 == "subclass" {print $6}') / $floor" | bc -l)"
  cnt=$("$build/placekb" query --db "$db" \
    "ep_inst(E), u_occurs(E, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'), acted_on(Ev, knowrob:'Bowl')" | grep -c '^Ev = ' || true)
  echo "knowrob $n placekb-query grasp answers $cnt"
done
