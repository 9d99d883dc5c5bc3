#!/usr/bin/python3
"""scikit-learn baseline for bench/learn.sh: the same selection and fits as placekb learn.

  learn_sklearn.py gen N SEED OUT      write N points of a 6-blob anisotropic mixture
  learn_sklearn.py thesis CSV          the thesis pipeline (SPEC §4) on the placement CSV
  learn_sklearn.py kmsil FILE          KMeans(n_init=10) + silhouette_score for k = 2..6
  learn_sklearn.py gmm FILE [INITDIR]  GaussianMixture(full, reg 1e-6, tol 1e-3) for k = 2..6
Each prints one JSON object; times are seconds of fitting only (no I/O, no imports).
"""
import csv
import json
import sys
import time

import numpy as np


def gen(n, seed, out):
    rng = np.random.default_rng(seed)
    centres = np.array([[0, 0], [6, 1], [1, 7], [7, 7], [13, 3], [4, 13]], float)
    k = len(centres)
    labels = rng.integers(0, k, n)
    chol = [np.array([[0.8, 0], [0.5, 0.6]]), np.array([[0.5, 0], [-0.3, 1.0]]),
            np.array([[1.0, 0], [0, 0.4]]), np.array([[0.7, 0], [0.4, 0.7]]),
            np.array([[0.6, 0], [0, 0.6]]), np.array([[0.9, 0], [-0.5, 0.5]])]
    z = rng.standard_normal((n, 2))
    X = np.empty((n, 2))
    for c in range(k):
        m = labels == c
        X[m] = centres[c] + z[m] @ chol[c].T
    np.savetxt(out, X, fmt="%.17g")


def von_mises(yaws):
    c, s = np.cos(yaws).mean(), np.sin(yaws).mean()
    r = min(1.0, float(np.hypot(c, s)))
    # Best-Fisher approximation (what a thesis-era script would use).
    if r < 0.53:
        kappa = 2 * r + r ** 3 + 5 * r ** 5 / 6
    elif r < 0.85:
        kappa = -0.4 + 1.39 * r + 0.43 / (1 - r)
    else:
        kappa = 1 / (r ** 3 - 4 * r ** 2 + 3 * r) if r < 1 - 1e-12 else 1e8
    return float(np.arctan2(s, c)), kappa


def thesis(path):
    from sklearn.cluster import KMeans
    from sklearn.metrics import silhouette_score
    from sklearn.mixture import GaussianMixture
    groups = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            vals = [row[c] for c in ("from-x", "from-y", "from-orient", "to-x", "to-y", "to-orient")]
            if "NIL" in vals or "" in vals or row["from-location"] in ("", "NIL") \
                    or row["to-location"] in ("", "NIL"):
                continue
            key = (row["kitchen_name"], row["human_name"], row["context"], row["table_name"],
                   row["object-type"])
            groups.setdefault(key, []).append([float(v) for v in vals])
    t0, c0 = time.perf_counter(), time.process_time()
    models = []
    for key, rows in sorted(groups.items()):
        if len(rows) < 10:
            continue
        A = np.array(rows)
        for role, X, yaw in (("storage", A[:, 0:2], A[:, 2]), ("destination", A[:, 3:5], A[:, 5])):
            score = None
            if role == "storage":
                k = 1
            else:
                best = None
                for kk in range(2, min(9, len(X) - 1) + 1):
                    lab = KMeans(n_clusters=kk, n_init=10, random_state=0).fit_predict(X)
                    s = silhouette_score(X, lab)
                    if best is None or s > best[0]:
                        best = (s, kk)
                score, k = best
            g = GaussianMixture(n_components=k, covariance_type="full", reg_covar=1e-6, tol=1e-3,
                                max_iter=100, random_state=0).fit(X)
            lab = g.predict(X)
            yaws = [von_mises(yaw[lab == c]) for c in range(k) if np.any(lab == c)]
            models.append({"type": key[4], "role": role, "k": k, "score": score,
                           "ll": float(g.score(X)), "yaws": len(yaws)})
    fit, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(json.dumps({"fit_s": fit, "fit_cpu_s": cpu, "models": models}))


def kmsil(path):
    from sklearn.cluster import KMeans
    from sklearn.metrics import silhouette_score
    X = np.loadtxt(path)
    t0, c0 = time.perf_counter(), time.process_time()
    scores = {}
    for k in range(2, 7):
        lab = KMeans(n_clusters=k, n_init=10, random_state=0).fit_predict(X)
        scores[k] = float(silhouette_score(X, lab))
    print(json.dumps({"fit_s": time.perf_counter() - t0, "fit_cpu_s": time.process_time() - c0,
                      "scores": scores}))


def initial_parameters(X, labels, k, reg_covar=1e-6):
    """scikit-learn's _initialize from hard k-means labels (the same labels placekb used)."""
    resp = np.zeros((len(X), k))
    resp[np.arange(len(X)), labels] = 1
    nk = resp.sum(axis=0) + 10 * np.finfo(resp.dtype).eps
    means = resp.T @ X / nk[:, None]
    prec = []
    for c in range(k):
        d = X - means[c]
        cov = (resp[:, c] * d.T) @ d / nk[c]
        cov.flat[::3] += reg_covar
        prec.append(np.linalg.inv(cov))
    return nk / len(X), means, np.array(prec)


def gmm(path, init_dir=None):
    """With init_dir, EM starts from the k-means labels placekb wrote (init<k>.txt), so both
    sides climb from the same start and their log-likelihoods are comparable; sklearn still
    runs (and pays for) its own k-means inside fit()."""
    import os
    from sklearn.mixture import GaussianMixture
    X = np.loadtxt(path)
    fit, cpu, ll, iters = 0.0, 0.0, {}, {}
    for k in range(2, 7):
        init = {}
        f = os.path.join(init_dir, f"init{k}.txt") if init_dir else None
        if f and os.path.exists(f):
            w, m, p = initial_parameters(X, np.loadtxt(f, dtype=int), k)
            init = {"weights_init": w, "means_init": m, "precisions_init": p}
        t0, c0 = time.perf_counter(), time.process_time()
        g = GaussianMixture(n_components=k, covariance_type="full", reg_covar=1e-6, tol=1e-3,
                            max_iter=100, random_state=0, **init).fit(X)
        fit += time.perf_counter() - t0
        cpu += time.process_time() - c0
        ll[k] = float(g.score(X))
        iters[k] = int(g.n_iter_)
    print(json.dumps({"fit_s": fit, "fit_cpu_s": cpu, "ll": ll, "iters": iters}))


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "gen":
        gen(int(sys.argv[2]), int(sys.argv[3]), sys.argv[4])
    elif cmd == "thesis":
        thesis(sys.argv[2])
    elif cmd == "kmsil":
        kmsil(sys.argv[2])
    elif cmd == "gmm":
        gmm(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
    else:
        sys.exit(f"unknown command {cmd}")
