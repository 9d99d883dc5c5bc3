#!/usr/bin/python3
"""The rospy side of `make test-ros` (tests/ros/test_ros.sh starts the master and the node).

Calls placekb-ros through client classes that genpy generated from the SHARED .srv files
(../shared/data/costmap_learning), as CRAM's client would, and checks every answer field
against the library's own answer, `placekb costmap TYPE --json` (the query of SPEC §5,
model thesis): the chapter-5 scenarios of tests/costmap_test.cpp, with the reference's
differences of SPEC §10 (learned weights not renormalised, the 14·sqrt(λmax) box, angles
as mean and variance, a failed call when nothing is left). Also: md5sums, the storage
costmap, GetSymbolicLocation, key fallback, bad requests failing while the node lives,
and a store relearned while the node runs.

    check_node.py --build BUILD --db STORE --srv-ours DIR --srv-shared DIR --node-pid PID
"""
import argparse, itertools, json, math, os, subprocess, sys

from checks import alive, check, close, failures, finish, placekb_json
import rospy
import rosservice
import genmsg.msg_loader as msg_loader
import genmsg.gentools as gentools
from costmap_learning.srv import (GetCostmap, GetCostmapRequest, GetSymbolicLocation,
                                  GetSymbolicLocationRequest)

MD5_COSTMAP = "fa8128cd0094d2afeddab2bff5c491ff"
MD5_LOCATION = "f99e5ce592d1f9719ae5bfd0ede0ea32"
KEY = dict(context="TABLE-SETTING", name="THOMAS", kitchen="KITCHEN", table_id="rectangular_table")

ap = argparse.ArgumentParser()
for a in ("--build", "--db", "--srv-ours", "--srv-shared"):
    ap.add_argument(a, required=True)
ap.add_argument("--node-pid", type=int, required=True)
ap.add_argument("--two-pid", type=int, required=True, help="the node on the two-human store, ns /two")
args = ap.parse_args()



def node_alive(pid=None):
    return alive(pid or args.node_pid)


def cli(*argv):
    return placekb_json(args.build, args.db, *argv)


def library_costmap(type_, placed=(), storage=False):
    argv = ["costmap", type_, "--json", "--resolution", "0.05", "--model", "thesis"]
    for t, x, y in placed:
        argv += ["--placed", f"{t}:{x!r},{y!r}"]
    if storage:
        argv.append("--storage")
    return cli(*argv)


# ---- md5sums ------------------------------------------------------------------------
def srv_md5(d, name):
    ctx = msg_loader.MsgContext.create_default()
    spec = msg_loader.load_srv_from_file(ctx, os.path.join(d, name + ".srv"),
                                         "costmap_learning/" + name)
    msg_loader.load_depends(ctx, spec, {"geometry_msgs": ["/usr/share/geometry_msgs/msg"],
                                        "std_msgs": ["/usr/share/std_msgs/msg"]})
    return gentools.compute_md5(ctx, spec)


for name, want in (("GetCostmap", MD5_COSTMAP), ("GetSymbolicLocation", MD5_LOCATION)):
    check(srv_md5(args.srv_shared, name) == want, f"shared {name}.srv md5 is {want}")
    check(srv_md5(args.srv_ours, name) == want, f"ros/srv/{name}.srv md5 is {want}")
check(GetCostmap._md5sum == MD5_COSTMAP, "genpy client GetCostmap md5")
check(GetSymbolicLocation._md5sum == MD5_LOCATION, "genpy client GetSymbolicLocation md5")

rospy.init_node("placekb_test_ros_client", anonymous=True, disable_signals=True)
rospy.wait_for_service("/get_costmap", timeout=30)
rospy.wait_for_service("/get_symbolic_location", timeout=30)
for service, md5, type_ in (("/get_costmap", MD5_COSTMAP, "costmap_learning/GetCostmap"),
                            ("/get_symbolic_location", MD5_LOCATION,
                             "costmap_learning/GetSymbolicLocation")):
    headers = rosservice.get_service_headers(service, rosservice.get_service_uri(service))
    check(headers.get("md5sum") == md5, f"{service} advertises md5 {md5}: {headers}")
    check(headers.get("type") == type_, f"{service} advertises type {type_}")
node = rosservice.get_service_node("/get_costmap")
check(node == "/learning_vr", f"the node is /learning_vr, not {node}")

get_costmap = rospy.ServiceProxy("/get_costmap", GetCostmap, persistent=True)
get_location = rospy.ServiceProxy("/get_symbolic_location", GetSymbolicLocation, persistent=True)


def call(type_, placed=(), location="IslandArea", **key):
    k = dict(KEY, **key)
    return get_costmap(GetCostmapRequest(
        object_type=type_, placed_x_object_positions=[p[1] for p in placed],
        placed_y_object_positions=[p[2] for p in placed],
        placed_object_types=[p[0] for p in placed], location=location, **k))


def fails(fn, *a, **kw):
    """The error message of a call that must fail, or None when it succeeded."""
    try:
        fn(*a, **kw)
    except rospy.ServiceException as e:
        return str(e)
    return None


# ---- field-by-field comparison -------------------------------------------------------
full_models = {}


def learned_weights(type_, role):
    k = (type_, role)
    if k not in full_models:
        cm = library_costmap(type_, storage=(role == "storage"))
        full_models[k] = {c["index"]: c["weight"] for c in cm["components"]}
        check(close(sum(full_models[k].values()), 1.0, 1e-9), f"{k}: learned weights sum to 1")
    return full_models[k]


def compare(what, resp, lib):
    comps = lib["components"]
    n = len(comps)
    check(n > 0, f"{what}: the library leaves components")
    check(len(resp.means) == 2 * n and len(resp.covs) == 4 * n and len(resp.weights) == n
          and len(resp.bottem_lefts) == n and len(resp.widths) == n and len(resp.heights) == n
          and len(resp.angles) == 2 * n, f"{what}: array lengths for {n} components")
    if len(resp.weights) != n:
        return
    weights = learned_weights(lib["type"], lib["role"])
    for i, c in enumerate(comps):
        mx, my = c["mean"]
        xx, xy, yy = c["cov"]
        lmax = (xx + yy) / 2 + math.sqrt(((xx - yy) / 2) ** 2 + xy * xy)
        side = 14.0 * math.sqrt(lmax)
        w = f"{what}: component {c['index']}"
        check(close(resp.means[2 * i], mx) and close(resp.means[2 * i + 1], my), f"{w} mean")
        check(all(close(a, b) for a, b in zip(resp.covs[4 * i:4 * i + 4], (xx, xy, xy, yy))),
              f"{w} cov row-major")
        check(close(resp.weights[i], weights[c["index"]]), f"{w} learned weight (not renormalised)")
        check(close(resp.widths[i], side, 1e-9) and close(resp.heights[i], side, 1e-9),
              f"{w} box side 14 sqrt(lmax) = {side}: {resp.widths[i]} x {resp.heights[i]}")
        bl = resp.bottem_lefts[i]
        check(close(bl.x, mx - side / 2, 1e-9) and close(bl.y, my - side / 2, 1e-9) and bl.z == 0.0,
              f"{w} bottom left = mean - side/2, z 0")
        check(close(resp.angles[2 * i], c["yaw"]["mu"])
              and close(resp.angles[2 * i + 1], c["yaw"]["var"]), f"{w} angles (mu, var)")


def scenario(what, type_, placed=()):
    lib = library_costmap(type_, placed)
    compare(what, call(type_, placed), lib)
    return lib


def at(type_, c):
    return (type_, c["mean"][0], c["mean"][1])


# The thesis chapter-5 scenarios (tests/costmap_test.cpp), with CRAM's names.
spoon = library_costmap("SPOON")
bowl = library_costmap("BOWL")
check(spoon["type"] == "SpoonSoup" and bowl["type"] == "BowlLarge", "CRAM names resolve")
S, B = spoon["components"], bowl["components"]
lib = scenario("a. nothing placed", "SPOON")
check(len(lib["components"]) == len(S), "a. every component")
for c in S:
    lib = scenario(f"b. a spoon at component {c['index']}", "SPOON", [at("SPOON", c)])
    check(len(lib["components"]) == len(S) - 1, "b. the other n-1")
related = {}
for b in B:
    lib = scenario(f"c. a bowl at component {b['index']}", "SPOON", [at("BOWL", b)])
    check(lib["rule"] == "relation" and len(lib["components"]) == 1, "c. exactly the related spoon")
    related[b["index"]] = lib["components"][0]
for b in B:
    lib = scenario(f"d. bowl {b['index']} and its related spoon", "SPOON",
                   [at("BOWL", b), at("SPOON", related[b["index"]])])
    check(lib["rule"] == "cut", "d. the cut costmap")
for bi, bj in itertools.combinations(B, 2):
    scenario(f"e. bowls {bi['index']} and {bj['index']}", "SPOON", [at("BOWL", bi), at("BOWL", bj)])
placed = [at("BOWL", B[0]), at("BOWL", B[1]), at("SPOON", related[B[0]["index"]]),
          ("CUP", -0.75, 1.5)]
first = call("SPOON", placed)
compare("f. four placed", first, library_costmap("SPOON", placed))
for perm in itertools.permutations(placed):
    r = call("SPOON", list(perm))
    check(r.means == first.means and r.weights == first.weights and r.angles == first.angles,
          f"f. permutation {perm} gives the identical answer")
msg = fails(call, "SPOON", [at("SPOON", c) for c in S])
check(msg is not None and "no costmap left for SPOON" in msg,
      f"g. every spoon taken: the call fails with 'no costmap left for SPOON': {msg}")
scenario("aliases: spoon given a bowl at (-0.75, 1.06)", "SPOON", [("BOWL", -0.75, 1.06)])
scenario("VR names work too", "SpoonSoup", [("BowlLarge", -0.75, 1.06)])
for t in ("BOWL", "CUP", "KNIFE", "PLATE", "MILK", "BOTTLE", "BREAKFAST-CEREAL"):
    scenario(f"{t}, nothing placed", t)
    scenario(f"{t} given a bowl at (-0.67, 1.055)", t, [("BOWL", -0.67, 1.055)])

# ---- storage vs destination, GetSymbolicLocation -----------------------------------
def locate(type_, storage):
    return get_location(GetSymbolicLocationRequest(object_type=type_, storage=storage, **KEY)).location


for t in ("SPOON", "BOWL", "CUP", "MILK"):
    want_s = cli("locate", t, "--storage", "--json")["location"]
    want_d = cli("locate", t, "--json")["location"]
    check(locate(t, True) == want_s, f"GetSymbolicLocation {t} storage = {want_s}")
    check(locate(t, False) == want_d, f"GetSymbolicLocation {t} destination = {want_d}")
    lib = library_costmap(t, storage=True)
    compare(f"{t} at its storage location {want_s}", call(t, location=want_s), lib)
    # The reference's storage costmap ignores the placed objects.
    compare(f"{t} storage, objects placed", call(t, [(t, -0.7, 1.2)], location=want_s), lib)
    # Any other location (CRAM cuts the name at its first '_') gives the destination.
    compare(f"{t} at {want_s.split('_')[0]}", call(t, location=want_s.split("_")[0]),
            library_costmap(t))
check(locate("SPOON", True) == "SinkDrawerLeftTop_05qp", "the thesis spoon is kept in SinkDrawerLeftTop_05qp")
check(locate("SPOON", False) == "IslandArea", "the thesis spoon goes to IslandArea")

# ---- key fallback, bad requests -----------------------------------------------------
compare("key fallback (every field unknown, one stored value each)",
        call("SPOON", [("BOWL", -0.75, 1.06)], kitchen="kitchen", name="", context="x",
             table_id="round_table"), library_costmap("SPOON", [("BOWL", -0.75, 1.06)]))
check(locate("SPOON", False) == locate("SPOON", False), "GetSymbolicLocation again")


def bad(what, expect, fn, *a, **kw):
    msg = fails(fn, *a, **kw)
    check(msg is not None and expect in msg, f"{what}: fails with '{expect}': {msg}")
    check(node_alive(), f"{what}: the node lives on")
    compare(f"after {what}", call("SPOON"), library_costmap("SPOON"))


bad("unequal lengths", "must have the same length", lambda: get_costmap(GetCostmapRequest(
    object_type="SPOON", placed_x_object_positions=[-0.7, -0.6], placed_y_object_positions=[1.0],
    placed_object_types=["BOWL", "BOWL"], location="IslandArea", **KEY)))
bad("types longer than positions", "must have the same length", lambda: get_costmap(
    GetCostmapRequest(object_type="SPOON", placed_x_object_positions=[-0.7],
                      placed_y_object_positions=[1.0], placed_object_types=["BOWL", "CUP"],
                      location="IslandArea", **KEY)))
bad("unknown queried type", "unknown type TRAY", call, "TRAY")
bad("empty queried type", "object_type is empty", call, "")
bad("unknown type, GetSymbolicLocation", "unknown type TRAY", locate, "TRAY", False)
compare("a placed type without a model is ignored", call("SPOON", [("TRAY", -0.7, 1.2)]),
        library_costmap("SPOON"))

# Two stored humans: one that is not stored fails listing them; each one answers.
rospy.wait_for_service("/two/get_costmap", timeout=30)
two = rospy.ServiceProxy("/two/get_costmap", GetCostmap)
def call_two(name):
    return two(GetCostmapRequest(object_type="SPOON", name=name, context="TABLE-SETTING",
                                 kitchen="KITCHEN", table_id="rectangular_table",
                                 location="IslandArea"))
msg = fails(call_two, "NOBODY")
check(msg is not None and "choose one of ANNA, THOMAS" in msg,
      f"ambiguous key: fails listing the stored humans: {msg}")
check(node_alive(args.two_pid), "ambiguous key: the node lives on")
for human in ("ANNA", "THOMAS"):
    r = call_two(human)
    check(len(r.weights) == len(S), f"two humans: {human} answers ({len(r.weights)} components)")

# ---- a store relearned while the node runs ------------------------------------------
before = call("BOWL")
subprocess.run([os.path.join(args.build, "placekb"), "--db", args.db, "learn", "--criterion",
                "bic", "--max-components", "3"], check=True, stdout=subprocess.DEVNULL)
full_models.clear()
after_lib = library_costmap("BOWL")
after = call("BOWL")
compare("relearned store (bic, at most 3 components)", after, after_lib)
check(len(after.weights) != len(before.weights) or after.means != before.means,
      "the relearned answer differs from the first")
check(node_alive(), "the node lives after all of it")

get_costmap.close()
get_location.close()
finish("test-ros")
