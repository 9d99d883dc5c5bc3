#!/usr/bin/python3
"""The ~model arrangement node of `make test-ros` (tests/ros/test_ros.sh starts it in
namespace /arr): its answers against the library's own arrangement costmap,
`placekb costmap TYPE --model arrangement --json` (SPEC §8), and against what the
arrangement promises independently of its numbers: the spoon's components follow the
placed bowl (all of them at the bowl's seat, within 30 cm of it), weights sum to 1, and
with nothing placed every learned seat gets a place.

    check_arrangement.py --build BUILD --db STORE --node-pid PID
"""
import argparse, json, math, os, subprocess, sys

from checks import alive, check, close, finish, placekb_json
import rospy
from costmap_learning.srv import GetCostmap, GetCostmapRequest

KEY = dict(context="TABLE-SETTING", name="THOMAS", kitchen="KITCHEN", table_id="rectangular_table")
ap = argparse.ArgumentParser()
ap.add_argument("--build", required=True)
ap.add_argument("--db", required=True)
ap.add_argument("--node-pid", type=int, required=True)
args = ap.parse_args()


def cli(*argv):
    return placekb_json(args.build, args.db, *argv)


def library(type_, placed=()):
    argv = ["costmap", type_, "--json", "--model", "arrangement"]
    for t, x, y in placed:
        argv += ["--placed", f"{t}:{x!r},{y!r}"]
    return cli(*argv)


rospy.init_node("placekb_test_ros_arrangement", anonymous=True, disable_signals=True)
rospy.wait_for_service("/arr/get_costmap", timeout=30)
get_costmap = rospy.ServiceProxy("/arr/get_costmap", GetCostmap)


def call(type_, placed=()):
    return get_costmap(GetCostmapRequest(
        object_type=type_, placed_x_object_positions=[p[1] for p in placed],
        placed_y_object_positions=[p[2] for p in placed],
        placed_object_types=[p[0] for p in placed], location="IslandArea", **KEY))


def compare(what, r, lib):
    cs = lib["components"]
    check(len(r.weights) == len(cs), f"{what}: {len(r.weights)} components, library {len(cs)}")
    for i, c in enumerate(cs[:len(r.weights)]):
        check(close(r.means[2 * i], c["mean"][0]) and close(r.means[2 * i + 1], c["mean"][1]),
              f"{what}: mean {i}")
        xx, xy, yy = c["cov"]
        check(all(close(a, b) for a, b in zip(r.covs[4 * i:4 * i + 4], (xx, xy, xy, yy))),
              f"{what}: cov {i}")
        check(close(r.weights[i], c["weight"]), f"{what}: weight {i}")
        check(close(r.angles[2 * i], c["yaw"]["mu"]), f"{what}: yaw mean {i}")
        # The angle variance from kappa, computed here with the series of I1/I0.
        k = c["yaw"]["kappa"]
        if 0 < k < 500:
            i0 = sum((k / 2) ** (2 * m) / math.factorial(m) ** 2 for m in range(80))
            i1 = sum((k / 2) ** (2 * m + 1) / (math.factorial(m) * math.factorial(m + 1))
                     for m in range(80))
            check(close(r.angles[2 * i + 1], -2 * math.log(i1 / i0), 1e-6),
                  f"{what}: yaw variance {i} from kappa {k}")
    check(close(sum(r.weights), 1.0), f"{what}: weights sum to 1 ({sum(r.weights)})")


bowl = ("BowlLarge", -0.75, 1.06)
r = call("SPOON", [bowl])
compare("spoon given a bowl", r, library("SpoonSoup", [bowl]))
for i in range(len(r.weights)):
    d = math.hypot(r.means[2 * i] - bowl[1], r.means[2 * i + 1] - bowl[2])
    check(d < 0.30, f"spoon given a bowl: component {i} is {d:.3f} m from the bowl")

seats = cli("seats", "--json")
r0 = call("BOWL")
compare("bowl, nothing placed", r0, library("BowlLarge"))
near = set()
for i in range(len(r0.weights)):
    x, y = r0.means[2 * i], r0.means[2 * i + 1]
    near.add(min(range(len(seats)), key=lambda s: math.hypot(seats[s]["x"] - x, seats[s]["y"] - y)))
check(near == set(range(len(seats))), f"bowl, nothing placed: every seat gets a place ({near})")

# Every seat holding a bowl: nothing is left, and the call fails as the reference's does.
full = [("BowlLarge", s["x"], s["y"]) for s in seats]
try:
    call("BOWL", full)
    check(False, "bowl with every seat taken: the call succeeded")
except rospy.ServiceException as e:
    check("no costmap left" in str(e), f"bowl with every seat taken: {e}")
check(alive(args.node_pid), "the arrangement node lives after all of it")
finish("test-ros arrangement")
