#!/usr/bin/env bash
# make test-ros: placekb-ros (ros/, SPEC §10) over the real ROS 1 protocol.
#   tests/ros/test_ros.sh [BUILD]      (default: build; needs `make ros` done)
# Starts `rosmaster --core` on a free loopback port, learns a store from the thesis CSV,
# starts the node through its launch file (roslaunch, ~db param), generates rospy client
# classes (genpy) from the SHARED .srv files and runs tests/ros/check_node.py against it.
# Everything it starts is stopped whatever happens (trap), and checked to be gone.
# Skips (exit 0, "SKIPPED") when ../shared/data or the ROS packages are absent.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
build="$(cd "${1:-$src/build}" && pwd)"
shared="$src/../shared/data"
csv="$shared/thesis_placements.csv"
srv_shared="$shared/costmap_learning"
PY=/usr/bin/python3  # Debian's, which sees rospy and genpy (a pyenv python3 does not)

skip() {
  echo "SKIPPED: test-ros: $*"
  exit 0
}
[[ -f "$csv" && -f "$srv_shared/GetCostmap.srv" && -f "$srv_shared/GetSymbolicLocation.srv" ]] ||
  skip "no ../shared/data (thesis_placements.csv, costmap_learning/*.srv)"
command -v rosmaster >/dev/null && command -v roslaunch >/dev/null &&
  [[ -x $PY ]] && $PY -c 'import rospy, genpy, genmsg, rosservice' 2>/dev/null &&
  [[ -f /usr/lib/genpy/gensrv_py.py && -d /usr/share/geometry_msgs/msg ]] ||
  skip "ROS packages missing (scripts/install-deps.sh ros)"
pkg="$build/ros/pkg/placekb_ros"
if [[ ! -x "$pkg/placekb-ros" || ! -x "$build/placekb" ]]; then
  echo "FAIL: test-ros: $pkg/placekb-ros or $build/placekb not built (make ros)" >&2
  exit 1
fi

dir="$(mktemp -d)"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive == 0 ]] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  # roslaunch's children (the node, rosout) must be gone too.
  if [[ -n "${node_pid:-}" ]] && kill -0 "$node_pid" 2>/dev/null; then
    echo "FAIL: test-ros: the node (pid $node_pid) outlived the test" >&2
    kill -KILL "$node_pid" 2>/dev/null || true
    rc=1
  fi
  if [[ $rc != 0 ]]; then
    echo "--- node log" >&2
    cat "$dir"/launch.log "$dir"/two.log >&2 2>/dev/null || true
  fi
  rm -rf "$dir"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

port="$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOSTNAME=127.0.0.1
export ROS_HOME="$dir/ros_home" ROS_LOG_DIR="$dir/ros_log"
export ROS_PACKAGE_PATH="$build/ros/pkg:/usr/share/rosout"  # not all of /usr/share: rospack would crawl it
unset ROS_IP ROS_NAMESPACE

rosmaster --core -p "$port" >"$dir/master.log" 2>&1 &
pids+=($!)

# The store: the thesis CSV, learned with the defaults.
store="$dir/thesis.db"
"$build/placekb" --db "$store" import-csv "$csv" >/dev/null
"$build/placekb" --db "$store" learn >/dev/null

# A second store with two humans (THOMAS, and ANNA as a copy), for the ambiguous key,
# served by a second node in namespace /two (the service names are relative).
two="$dir/two.db"
sed 's/,THOMAS,/,ANNA,/' "$csv" >"$dir/anna.csv"
"$build/placekb" --db "$two" import-csv "$csv" >/dev/null
"$build/placekb" --db "$two" import-csv "$dir/anna.csv" >/dev/null
"$build/placekb" --db "$two" learn >/dev/null

# The client classes, generated from the shared definitions (not from ros/srv).
gen="$dir/py/costmap_learning"
mkdir -p "$gen/srv"
touch "$gen/__init__.py"
$PY /usr/lib/genpy/gensrv_py.py -p costmap_learning -o "$gen/srv" \
  -I "costmap_learning:$srv_shared" -I geometry_msgs:/usr/share/geometry_msgs/msg \
  -I std_msgs:/usr/share/std_msgs/msg "$srv_shared/GetCostmap.srv" "$srv_shared/GetSymbolicLocation.srv"
$PY /usr/lib/genpy/gensrv_py.py -p costmap_learning -o "$gen/srv" --initpy

for _ in $(seq 100); do
  $PY -c "import xmlrpc.client as x; x.ServerProxy('$ROS_MASTER_URI').getPid('/t')" \
    >/dev/null 2>&1 && break
  sleep 0.1
done

# The node, through its launch file (the master is already up, so roslaunch uses it).
roslaunch placekb_ros costmap_learning_with_params.launch db:="$store" \
  >"$dir/launch.log" 2>&1 &
launch_pid=$!
pids+=($launch_pid)
for _ in $(seq 1200); do  # the node is roslaunch's child (roslaunch is slow to start)
  node_pid="$(pgrep -P "$launch_pid" -f "^$pkg/placekb-ros" || true)"
  [[ -n "$node_pid" ]] && break
  sleep 0.1
done
[[ -n "${node_pid:-}" ]] || { echo "FAIL: test-ros: the node did not start" >&2; exit 1; }

"$pkg/placekb-ros" --db "$two" __ns:=/two >"$dir/two.log" 2>&1 &
two_pid=$!
pids+=($two_pid)

PYTHONPATH="$dir/py${PYTHONPATH:+:$PYTHONPATH}" $PY "$here/check_node.py" --build "$build" \
  --db "$store" --srv-ours "$src/ros/srv" --srv-shared "$srv_shared" --node-pid "$node_pid" --two-pid "$two_pid"

# The arrangement model (SPEC §8) from a node started with --model arrangement.
"$pkg/placekb-ros" --db "$store" --model arrangement __ns:=/arr >"$dir/arr.log" 2>&1 &
arr_pid=$!
pids+=($arr_pid)
PYTHONPATH="$dir/py${PYTHONPATH:+:$PYTHONPATH}" $PY "$here/check_arrangement.py" --build "$build" \
  --db "$store" --node-pid "$arr_pid"

# An unknown ~model is refused at start, clearly.
if out="$("$pkg/placekb-ros" --db "$store" --model bogus __name:=placekb_model_check 2>&1)"; then
  echo "FAIL: test-ros: --model bogus was accepted" >&2
  exit 1
fi
grep -q "expected thesis or arrangement" <<<"$out" || { echo "FAIL: test-ros: unclear --model refusal: $out" >&2; exit 1; }
# A store that does not exist is refused, not created.
if "$pkg/placekb-ros" --db "$dir/missing.db" __name:=placekb_missing_check >/dev/null 2>&1 ||
  [[ -e "$dir/missing.db" ]]; then
  echo "FAIL: test-ros: a missing store was not refused" >&2
  exit 1
fi
echo "test-ros: OK"
