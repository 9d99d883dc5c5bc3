#!/bin/sh
# Learner benchmarks against scikit-learn in one run, printing ratios:
#   bench/learn.sh BUILD_DIR
# 1. the thesis CSV: fit time inside each (placekb learn --force, both models and the thesis
#    models alone, vs the sklearn pipeline), placekb_learn/1 called from swipl on a fresh
#    copy of an imported store (wall median of 5, timed inside swipl around the call), and
#    whole-process time (placekb import-csv + learn vs python3 learn_sklearn.py thesis);
# 2. k-means (n_init 10) + silhouette for k = 2..6 at n = 10k;
# 3. GMM fits for k = 2..6 at n = 1M, with the mean log-likelihoods compared (sklearn starts
#    from the same k-means labels, so both climb from the same start).
# Wall and CPU times are both printed: on a loaded machine CPU time is the steadier one.
set -eu
BUILD=${1:?usage: bench/learn.sh BUILD_DIR}
HERE=$(cd "$(dirname "$0")" && pwd)
PY=/usr/bin/python3
CSV=${PLACEKB_THESIS_CSV:-$HERE/../../shared/data/thesis_placements.csv}
DIR=$(mktemp -d /tmp/placekb_learn_bench.XXXXXX)
trap 'rm -rf "$DIR"' EXIT
export PLACEKB_BENCH_DIR="$DIR" PLACEKB_THESIS_CSV="$CSV"

echo "generating data in $DIR" >&2
$PY "$HERE/baselines/learn_sklearn.py" gen 10000 1 "$DIR/p10k.txt"
$PY "$HERE/baselines/learn_sklearn.py" gen 1000000 2 "$DIR/p1m.txt"

echo "placekb (Google Benchmark) ..." >&2
"$BUILD/bench/learn_bench" --benchmark_format=json --benchmark_out="$DIR/cpp.json" \
  --benchmark_out_format=json >/dev/null
echo "scikit-learn ..." >&2
$PY "$HERE/baselines/learn_sklearn.py" thesis "$CSV" >"$DIR/py_thesis.json"
$PY "$HERE/baselines/learn_sklearn.py" kmsil "$DIR/p10k.txt" >"$DIR/py_kmsil.json"
$PY "$HERE/baselines/learn_sklearn.py" gmm "$DIR/p1m.txt" "$DIR" >"$DIR/py_gmm.json"

$PY - "$DIR" "$BUILD" "$CSV" "$HERE" <<'PYEOF'
import json, os, resource, shutil, statistics, subprocess, sys, time
d, build, csv, here = sys.argv[1:5]
cpp = {b["name"].split("/")[0]: b for b in json.load(open(f"{d}/cpp.json"))["benchmarks"]}
py = {n: json.load(open(f"{d}/py_{n}.json")) for n in ("thesis", "kmsil", "gmm")}

def ms(b, key):  # Google Benchmark reports in the benchmark's unit (ms here)
    return b[key] / 1000.0

def run(cmds):
    """Wall and CPU seconds of running cmds one after another (median of 5)."""
    walls, cpus = [], []
    for _ in range(5):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        for c in cmds:
            subprocess.run(c, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        db = f"{d}/w.db"
        for suffix in ("", "-wal", "-shm"):
            if os.path.exists(db + suffix):
                os.remove(db + suffix)
    return statistics.median(walls), statistics.median(cpus)

placekb = f"{build}/placekb"
db = f"{d}/w.db"

# placekb_learn/1 from swipl, both models, on fresh copies of one imported store.
src_dir = os.path.dirname(here)
fresh = f"{d}/fresh.db"
subprocess.run([placekb, "--db", fresh, "import-csv", csv], check=True,
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
goal = ("use_module(library(placekb)), current_prolog_flag(argv, [F|_]), placekb_open(F), "
        "statistics(cputime, C0), get_time(T0), placekb_learn([]), get_time(T1), "
        "statistics(cputime, C1), W is T1 - T0, C is C1 - C0, format('~6f ~6f~n', [W, C]), "
        "placekb_close")
pl_w, pl_c = [], []
for i in range(5):
    copy = f"{d}/copy{i}.db"
    shutil.copyfile(fresh, copy)
    out = subprocess.run(["swipl", "-q", "-p", f"library={src_dir}/prolog",
                          "-p", f"foreign={build}/lib", "-g", goal, "-t", "halt", "--", copy],
                         check=True, capture_output=True, text=True).stdout.split()
    pl_w.append(float(out[0]))
    pl_c.append(float(out[1]))
ours_w, ours_c = run([[placekb, "--db", db, "import-csv", csv], [placekb, "--db", db, "learn"]])
base_w, base_c = run([["/usr/bin/python3", f"{here}/baselines/learn_sklearn.py", "thesis", csv]])
# What two process starts cost here before any work: the floor under the whole-process row.
floor_w, _ = run([[placekb, "--version"], [placekb, "--version"]])
true_w, _ = run([["/bin/true"], ["/bin/true"]])

rows = []
def row(name, ours_wall, ours_cpu, base_wall, base_cpu, target):
    rows.append((name, ours_wall, base_wall, base_wall / ours_wall, ours_cpu, base_cpu,
                 base_cpu / ours_cpu, target))

t = cpp["BM_LearnThesis"]
row("thesis CSV: fit, both models", ms(t, "real_time"), ms(t, "cpu_time"), py["thesis"]["fit_s"],
    py["thesis"]["fit_cpu_s"], 50)
t = cpp["BM_LearnThesisModelsOnly"]
row("thesis CSV: fit, thesis models", ms(t, "real_time"), ms(t, "cpu_time"),
    py["thesis"]["fit_s"], py["thesis"]["fit_cpu_s"], 100)
row("thesis CSV: placekb_learn/1 in swipl", statistics.median(pl_w), statistics.median(pl_c),
    py["thesis"]["fit_s"], py["thesis"]["fit_cpu_s"], 50)
row("thesis CSV: whole process", ours_w, ours_c, base_w, base_c, 100)
t = cpp["BM_KMeansSilhouette10k"]
row("k-means + silhouette, n=10k, k=2..6", ms(t, "real_time"), ms(t, "cpu_time"),
    py["kmsil"]["fit_s"], py["kmsil"]["fit_cpu_s"], 20)
t = cpp["BM_Gmm1M"]
row("GMM k=2..6, n=1M", ms(t, "real_time"), ms(t, "cpu_time"), py["gmm"]["fit_s"],
    py["gmm"]["fit_cpu_s"], 10)

print(f"{'benchmark':38} {'placekb s':>10} {'sklearn s':>10} {'ratio':>7}   "
      f"{'cpu ours':>9} {'cpu skl':>9} {'ratio':>7}  target")
for r in rows:
    print(f"{r[0]:38} {r[1]:10.4f} {r[2]:10.4f} {r[3]:6.1f}x   {r[4]:9.4f} {r[5]:9.4f} {r[6]:6.1f}x"
          f"  >= {r[7]}x {'ok' if r[3] >= r[7] else 'MISSED (wall)'}")

print(f"\nwhole process = placekb import-csv + placekb learn; two starts of `placekb --version` "
      f"take {floor_w * 1e3:.1f} ms here, two of /bin/true {true_w * 1e3:.1f} ms")
print("\nsilhouette scores (k-means labels, n=10k)")
for k in range(2, 7):
    ours, ref = cpp["BM_KMeansSilhouette10k"][f"sil{k}"], py["kmsil"]["scores"][str(k)]
    print(f"  k={k}: placekb {ours:.6f} sklearn {ref:.6f} diff {abs(ours - ref):.1e}")
print("GMM mean log-likelihood (n=1M, same initial labels)")
for k in range(2, 7):
    ours, ref = cpp["BM_Gmm1M"][f"ll{k}"], py["gmm"]["ll"][str(k)]
    print(f"  k={k}: placekb {ours:.6f} sklearn {ref:.6f} diff {abs(ours - ref):.1e} "
          f"{'ok' if abs(ours - ref) < 1e-3 else 'DIFFERS'}  iterations {int(cpp['BM_Gmm1M'][f'it{k}'])}"
          f" / {py['gmm']['iters'][str(k)]}")
print("thesis destination k per type (sklearn pipeline)")
print("  " + ", ".join(f"{m['type']}={m['k']}" for m in py["thesis"]["models"] if m["role"] == "destination"))
PYEOF
