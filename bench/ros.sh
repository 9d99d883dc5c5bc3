#!/usr/bin/env bash
# placekb-ros round trip (SPEC §10, issue 14): a rospy client calls get_costmap over one
# persistent connection, with and without placed objects; p50/p99 per call end to end,
# next to the same answer computed in-process (ros/bench_inprocess.cpp, no ROS).
#   bench/ros.sh [BUILD_DIR] [N]      (default: build, 5000 calls per case)
# Needs `make ros` (BUILD_DIR/ros/...) and the thesis CSV
# ($PLACEKB_THESIS_CSV, else ../shared/data/thesis_placements.csv). Target: p50 <= 300 us.
# Prints "LABEL  p50 X us  p99 Y us" lines (bench/run parses them).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(dirname "$here")"
build="$(cd "${1:-$src/build}" && pwd)"
n="${2:-5000}"
csv="${PLACEKB_THESIS_CSV:-$src/../shared/data/thesis_placements.csv}"
PY=/usr/bin/python3
node="$build/ros/pkg/placekb_ros/placekb-ros"
[[ -x "$node" && -x "$build/ros/placekb-ros-bench" ]] || { echo "bench/ros.sh: make ros first" >&2; exit 1; }

dir="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 30); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  rm -rf "$dir"
}
trap cleanup EXIT

store="$dir/thesis.db"
"$build/placekb" --db "$store" import-csv "$csv" >/dev/null
"$build/placekb" --db "$store" learn >/dev/null

port="$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOSTNAME=127.0.0.1
export ROS_HOME="$dir/ros_home" ROS_LOG_DIR="$dir/ros_log"
rosmaster --core -p "$port" >"$dir/master.log" 2>&1 &
pids+=($!)
"$node" --db "$store" >"$dir/node.log" 2>&1 &
pids+=($!)

gen="$dir/py/costmap_learning"
mkdir -p "$gen/srv"
touch "$gen/__init__.py"
srv="$src/../shared/data/costmap_learning"
[[ -f "$srv/GetCostmap.srv" ]] || srv="$src/ros/srv"
$PY /usr/lib/genpy/gensrv_py.py -p costmap_learning -o "$gen/srv" -I "costmap_learning:$srv" \
  -I geometry_msgs:/usr/share/geometry_msgs/msg -I std_msgs:/usr/share/std_msgs/msg \
  "$srv/GetCostmap.srv" "$srv/GetSymbolicLocation.srv"
$PY /usr/lib/genpy/gensrv_py.py -p costmap_learning -o "$gen/srv" --initpy

echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
PYTHONPATH="$dir/py" $PY - "$n" <<'EOF'
import sys, time
import rospy
from costmap_learning.srv import GetCostmap, GetCostmapRequest
n = int(sys.argv[1])
rospy.init_node("placekb_bench_client", anonymous=True, disable_signals=True)
rospy.wait_for_service("/get_costmap", timeout=30)
proxy = rospy.ServiceProxy("/get_costmap", GetCostmap, persistent=True)
key = dict(context="TABLE-SETTING", name="THOMAS", kitchen="KITCHEN",
           table_id="rectangular_table", location="IslandArea")
cases = [("rospy round trip, nothing placed", GetCostmapRequest(object_type="SPOON", **key)),
         ("rospy round trip, 2 placed", GetCostmapRequest(
             object_type="SPOON", placed_x_object_positions=[-0.75, -0.68],
             placed_y_object_positions=[1.06, 1.77], placed_object_types=["BOWL", "BOWL"], **key))]
for label, req in cases:
    for _ in range(max(1, n // 10)):
        proxy(req)
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        r = proxy(req)
        ts.append(time.perf_counter() - t0)
    ts.sort()
    p50, p99 = ts[len(ts) // 2] * 1e6, ts[min(len(ts) - 1, int(0.99 * len(ts)))] * 1e6
    print(f"{label + f' ({len(r.weights)} components)':52} p50 {p50:.1f} us  p99 {p99:.1f} us  (n={n})",
          flush=True)
proxy.close()
EOF
"$build/ros/placekb-ros-bench" --db "$store" -n "$((n * 4))" | $PY -c '
import json, sys
for line in sys.stdin:
    d = json.loads(line)
    label = "%s (%d components)" % (d["what"], d["components"])
    print("%-52s p50 %.2f us  p99 %.2f us  (n=%d)" % (label, d["p50_us"], d["p99_us"], d["n"]))
'
