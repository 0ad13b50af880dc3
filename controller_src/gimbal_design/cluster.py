"""K-means clustering of trimmed conditions with the Calinski-Harabasz index (thesis 2.8.3.2).

scikit-learn's :class:`~sklearn.cluster.KMeans` (Lloyd, squared Euclidean
distance: eq 2.78) and :func:`~sklearn.metrics.calinski_harabasz_score`
(eqs 2.75-2.77) instead of hand-written versions; seeded (``random_state``)
with ``n_init`` restarts.

One thread. scikit-learn's Lloyd iteration splits the points over OpenMP
threads and adds each thread's partial sums of the centres into the shared
sums in the order the threads finish: with three threads or more the
centres and Calinski-Harabasz indices can change in their last bits from
run to run (seen with four), and with another thread count they differ
from one thread's. Every fit here runs with one OpenMP and one BLAS thread
(:func:`threadpoolctl.threadpool_limits`): the same bits for the same
features and seed, whatever the machine's number of cores.

Feature scaling. The thesis does not say how ``Gamma = [x_e | u_e | w_e]`` is
scaled. In raw units the trim torques (tens of N m) outweigh the angles (rad)
and the base motion (0.02-0.4 rad, rad/s, rad/s^2) by two orders of
magnitude, so raw K-means clusters the torque alone, and the outcome changes
with the unit system. The torques do not enter the Jacobians (the models are
affine in u), so clusters split on torque do not separate different linear
dynamics. ``"standardised"`` (z-score per column; columns that are constant
over the trims, the zero rates and friction states, are left at 0) gives
every quantity the same say and makes the clustering unit-free. Both are
computed and reported; the pipeline uses ``"standardised"``.
"""
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from .errors import DesignError

SCALINGS = ("standardised", "raw")
#: The numbers of clusters the Calinski-Harabasz sweep tries (thesis 2.8.3.2).
KS = range(2, 11)


def feature_scaling(gamma, scaling):
    """``(offset, scale)`` per column so that features are ``(gamma - offset) / scale``."""
    if scaling == "raw":
        return np.zeros(gamma.shape[1]), np.ones(gamma.shape[1])
    if scaling == "standardised":
        mean, std = gamma.mean(axis=0), gamma.std(axis=0)
        constant = std <= 1e-12 * np.maximum(1.0, np.abs(mean))
        return mean, np.where(constant, 1.0, std)
    raise DesignError(f"scaling must be one of {SCALINGS}, got {scaling!r}")


def kmeans(features, k, random_state=0, n_init=4):
    """scikit-learn's fitted :class:`~sklearn.cluster.KMeans` of ``features``, on one thread
    (module docstring: the same bits on every run, whatever the number of cores)."""
    from sklearn.cluster import KMeans

    with threadpool_limits(limits=1):
        return KMeans(n_clusters=k, n_init=n_init, random_state=random_state).fit(features)


def ch_sweep(features, ks=KS, random_state=0, n_init=4, sample=None, on_fit=None):
    """Calinski-Harabasz index for each k: ``{k: CH_k}``.

    Parameters
    ----------
    features : (n, d) array
    ks : iterable of int
    random_state : int
        Seed of the K-means initialisation and of the subsample.
    n_init : int
        K-means restarts (k-means++ seeding); the best inertia is kept.
    sample : int or None
        Evaluate the sweep on this many points drawn without replacement
        (speed); None uses every point.
    on_fit : callable or None
        Called with no argument after each k's K-means (a progress bar's ``update``).
    """
    from sklearn.metrics import calinski_harabasz_score

    if sample is not None and len(features) > sample:
        rng = np.random.default_rng(random_state)
        features = features[rng.choice(len(features), sample, replace=False)]
    table = {}
    for k in ks:
        km = kmeans(features, k, random_state, n_init)
        table[int(k)] = float(calinski_harabasz_score(features, km.labels_))
        if on_fit is not None:
            on_fit()
    return table


def best_k(table):
    """The k with the highest Calinski-Harabasz index (thesis: "the optimal number")."""
    return max(table, key=table.get)


@dataclass
class Clustering:
    """Final clustering of all trims: labels, centroids and representatives (row indices)."""

    k: int
    labels: np.ndarray
    centroids: np.ndarray
    representatives: np.ndarray
    sizes: np.ndarray


def cluster(features, k, random_state=0, n_init=4):
    """K-means on every point; each cluster's representative is its trim closest to the centroid."""
    km = kmeans(features, k, random_state, n_init)
    reps = np.empty(k, dtype=int)
    for i in range(k):
        members = np.flatnonzero(km.labels_ == i)
        d2 = np.sum((features[members] - km.cluster_centers_[i]) ** 2, axis=1)
        reps[i] = members[np.argmin(d2)]
    return Clustering(k, km.labels_, km.cluster_centers_, reps,
                      np.bincount(km.labels_, minlength=k))
