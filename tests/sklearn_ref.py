#!/usr/bin/python3
"""Independent reference results from scikit-learn / numpy for the learner tests.

Usage (data files are whitespace-separated text, one row per line):
  sklearn_ref.py silhouette POINTS LABELS          -> score
  sklearn_ref.py gmm POINTS K [SEED]               -> score(X) lower_bound n_iter bic, then K mean rows
  sklearn_ref.py vonmises MU KAPPA N SEED OUT      -> writes N numpy von Mises samples to OUT
  sklearn_ref.py select POINTS CRITERION MAX SEED  -> chosen k (thesis rule / min BIC)
"""
import sys

import numpy as np


def main(argv):
    cmd = argv[1]
    if cmd == "silhouette":
        from sklearn.metrics import silhouette_score
        X = np.loadtxt(argv[2], ndmin=2)
        labels = np.loadtxt(argv[3], dtype=int, ndmin=1)
        print(repr(float(silhouette_score(X, labels))))
    elif cmd == "gmm":
        from sklearn.mixture import GaussianMixture
        X = np.loadtxt(argv[2], ndmin=2)
        k = int(argv[3])
        seed = int(argv[4]) if len(argv) > 4 else 0
        g = GaussianMixture(n_components=k, covariance_type="full", reg_covar=1e-6, tol=1e-3,
                            max_iter=100, random_state=seed).fit(X)
        print(repr(float(g.score(X))), repr(float(g.lower_bound_)), g.n_iter_, repr(float(g.bic(X))))
        for m in g.means_:
            print(repr(float(m[0])), repr(float(m[1])))
    elif cmd == "vonmises":
        mu, kappa, n, seed = float(argv[2]), float(argv[3]), int(argv[4]), int(argv[5])
        rng = np.random.default_rng(seed)
        np.savetxt(argv[6], rng.vonmises(mu, kappa, n), fmt="%.17g")
    elif cmd == "select":
        from sklearn.cluster import KMeans
        from sklearn.metrics import silhouette_score
        from sklearn.mixture import GaussianMixture
        X = np.loadtxt(argv[2], ndmin=2)
        crit, mx, seed = argv[3], int(argv[4]), int(argv[5])
        if crit == "silhouette":
            ks = range(2, min(mx, len(X) - 1) + 1)
            scores = [silhouette_score(X, KMeans(n_clusters=k, n_init=10, random_state=seed)
                                       .fit_predict(X)) for k in ks]
            print(list(ks)[int(np.argmax(scores))])
        else:
            ks = range(1, min(mx, len(X)) + 1)
            bics = [GaussianMixture(n_components=k, random_state=seed).fit(X).bic(X) for k in ks]
            print(list(ks)[int(np.argmin(bics))])
    else:
        sys.exit(f"unknown command {cmd}")


if __name__ == "__main__":
    main(sys.argv)
