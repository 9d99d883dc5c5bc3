"""What the rospy checks of `make test-ros` share (check_node.py, check_arrangement.py):
counted checks that report and go on, float closeness, the node's liveness, and the
library's own JSON answers (`placekb ... --json`) to compare the node with."""
import json, os, subprocess, sys

failures = []
_count = [0]


def check(cond, what):
    _count[0] += 1
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", flush=True)


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except OSError:
        return False


def placekb_json(build, db, *argv):
    out = subprocess.run([os.path.join(build, "placekb"), "--db", db, *argv],
                         check=True, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def finish(name):
    print(f"{name}: {_count[0]} checks, {len(failures)} failed", flush=True)
    sys.exit(1 if failures else 0)
