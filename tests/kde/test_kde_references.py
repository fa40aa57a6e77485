"""Cross-checks of the Rust KDEs against independent implementations.

* The product-Gaussian KDE (Matlab `mvksdensity` semantics) against `scipy.stats.gaussian_kde`
  with its kernel covariance pinned to diag(h²), and against a sum of `multivariate_normal` pdfs.
* Botev's `kde2d` against the PyPI package KDE-diffusion (`kde_diffusion.kde2d`), a port checked
  stage by stage against Botev's Matlab code, on plain samples and on replicated lattice data.

KDE-diffusion solves for t* with `brentq`'s default `xtol=2e-12`, which on t* ≈ 4e-4 leaves
about 1e-9 relative error in t*; Matlab's `fzero` (and the Rust port) stop near machine
precision. The 1e-9 comparisons therefore run KDE-diffusion with a tight `xtol` (same algorithm,
same root); a separate test checks the stock package at the looser tolerance its solver allows.
"""

import functools
import sys

import numpy as np
import pytest
import scipy.optimize
from scipy.stats import gaussian_kde, multivariate_normal

import kde_diffusion

KDE2D_MODULE = sys.modules["kde_diffusion.kde2d"]
REL = 1e-9


def tight_kde2d(monkeypatch, *args):
    """`kde_diffusion.kde2d` with its root finder run to machine precision."""
    tight = functools.partial(scipy.optimize.brentq, xtol=1e-30, rtol=4 * np.finfo(float).eps)
    monkeypatch.setattr(KDE2D_MODULE, "brentq", tight)
    return kde_diffusion.kde2d(*args)


def pinned_scipy_kde(data, weights, h):
    """scipy's weighted Gaussian KDE with kernel covariance exactly diag(h²) (KDE reference §3.2)."""
    kde = gaussian_kde(data.T, weights=weights)
    kde._data_covariance = np.diag(h**2)
    kde._data_cho_cov = np.diag(h)
    kde.set_bandwidth(1.0)
    # If scipy's internals change, fail here rather than compare against another kernel.
    np.testing.assert_allclose(kde.covariance, np.diag(h**2), rtol=1e-15)
    return kde


def max_rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b) / np.abs(b)))


def compare_density(rust, ref):
    """Max relative error over entries above 1e-3 of the max, and max abs error over the max."""
    big = ref > 1e-3 * ref.max()
    return (
        float(np.max(np.abs(rust[big] - ref[big]) / ref[big])),
        float(np.max(np.abs(rust - ref)) / ref.max()),
    )


def lattice_grid(ranges):
    """Row-major lattice points (last axis fastest), as the Rust `Lattice`."""
    axes = [lo + step * np.arange(round((hi - lo) / step) + 1) for lo, hi, step in ranges]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1), axes


def assert_off_bin_edges(points, n, lo, hi):
    """Points on a histogram edge could be binned differently by floor() and searchsorted()."""
    u = (points - np.asarray(lo)) / (np.asarray(hi) - np.asarray(lo)) * n
    frac = np.abs(u - np.round(u))
    assert frac.min() > 1e-6, "choose a box that keeps the lattice off the bin edges"


def rust_kde2d(kde_eval, data, n, lo, hi):
    reply = kde_eval(
        {"op": "kde2d", "data": np.asarray(data).tolist(), "n": n, "min_xy": lo, "max_xy": hi}
    )
    reply["density"] = np.asarray(reply["density"]).reshape(reply["n"], reply["n"])
    return reply


# ---------------------------------------------------------------- product Gaussian (mvksdensity)


def test_product_kde_matches_scipy_on_scattered_weighted_data(kde_eval):
    rng = np.random.default_rng(0)
    data = rng.uniform(-1, 1, size=(200, 3)) * [0.02, 0.03, 0.8]
    weights = rng.uniform(0, 1, size=200)
    weights[::7] = 0.0
    h = np.array([0.004, 0.01, 0.1])
    points = rng.uniform(-1, 1, size=(300, 3)) * [0.025, 0.035, 0.9]
    reply = kde_eval(
        {
            "op": "product",
            "data": data.tolist(),
            "weights": weights.tolist(),
            "bandwidth": h.tolist(),
            "points": points.tolist(),
        }
    )
    ref = pinned_scipy_kde(data, weights, h)(points.T)
    assert max_rel(reply["density"], ref) < REL

    # Independently of scipy's KDE class: the weighted sum of normal pdfs.
    wn = weights / weights.sum()
    by_hand = sum(
        w * multivariate_normal(mean=x, cov=np.diag(h**2)).pdf(points) for x, w in zip(data, wn)
    )
    assert max_rel(reply["density"], by_hand) < REL


def test_product_kde_unweighted_is_uniform_weights(kde_eval):
    rng = np.random.default_rng(1)
    data = rng.normal(size=(50, 2))
    h = np.array([0.3, 0.5])
    points = rng.normal(size=(40, 2))
    reply = kde_eval(
        {
            "op": "product",
            "data": data.tolist(),
            "weights": None,
            "bandwidth": h.tolist(),
            "points": points.tolist(),
        }
    )
    ref = pinned_scipy_kde(data, None, h)(points.T)
    assert max_rel(reply["density"], ref) < REL


def test_lattice_fast_path_matches_scipy_on_the_reference_grid(kde_eval):
    # The KDE reference's 5 × 7 × 4 setup, evaluated on the grid itself.
    ranges = [(-0.02, 0.02, 0.01), (-0.03, 0.03, 0.01), (0.0, 0.6, 0.2)]
    points, _ = lattice_grid(ranges)
    x, y, a = points.T
    s = np.clip(1 - ((x - 0.003) / 0.025) ** 2 - ((y + 0.01) / 0.04) ** 2, 0, 1)
    w = s * (0.5 + 0.5 * np.cos(a - 0.27))
    h = np.array([0.01, 0.01, 0.2])
    reply = kde_eval(
        {
            "op": "lattice",
            "origin": [r[0] for r in ranges],
            "step": [r[2] for r in ranges],
            "shape": [5, 7, 4],
            "weights": w.tolist(),
            "bandwidth": h.tolist(),
        }
    )
    np.testing.assert_allclose(reply["points"], points, rtol=0, atol=1e-15)
    ref = pinned_scipy_kde(points, w, h)(points.T)
    assert max_rel(reply["density"], ref) < REL
    # The reported argmax is the grid maximum (the field has no exact ties).
    assert reply["argmax"] == int(np.argmax(ref))


def test_lattice_fast_path_matches_scipy_on_the_pick_up_lattice(kde_eval):
    deg = np.deg2rad
    ranges = [(-0.02, 0.02, 0.0025), (-0.06, 0.0, 0.0025), (deg(-45.0), deg(45.0), deg(2.5))]
    points, axes = lattice_grid(ranges)
    assert [len(a) for a in axes] == [17, 25, 37]
    h, x, a = points.T
    s = np.clip(1 - ((h - 0.0025) / 0.012) ** 2 - ((x + 0.0275) / 0.03) ** 2, 0, 1)
    g = np.clip(np.cos(a + deg(7.5)), 0, None)
    w = np.round(s * 10) / 10 * g
    step = np.array([r[2] for r in ranges])
    reply = kde_eval(
        {
            "op": "lattice",
            "origin": [r[0] for r in ranges],
            "step": step.tolist(),
            "shape": [17, 25, 37],
            "weights": w.tolist(),
            "bandwidth": step.tolist(),
        }
    )
    density = np.asarray(reply["density"])
    # scipy on all 15,725 data points, at a spread of 600 evaluation points.
    pick = np.random.default_rng(2).choice(len(points), size=600, replace=False)
    ref = pinned_scipy_kde(points, w, step)(points[pick].T)
    assert max_rel(density[pick], ref) < REL


def test_product_kde_errors_name_the_field(kde_eval):
    status, reply = kde_eval(
        {
            "op": "product",
            "data": [[0.0, 1.0]],
            "weights": None,
            "bandwidth": [0.1, -1.0],
            "points": [[0.0, 0.0]],
        },
        expect_ok=False,
    )
    assert status == 2
    assert "bandwidth[1] = -1" in reply["error"] and "> 0" in reply["error"]
    status, reply = kde_eval(
        {
            "op": "lattice",
            "origin": [0.0],
            "step": [1.0],
            "shape": [3],
            "weights": [0.0, 0.0, 0.0],
            "bandwidth": [1.0],
        },
        expect_ok=False,
    )
    assert status == 2 and "weights are zero" in reply["error"]


# ------------------------------------------------------------------------------ Botev kde2d


def correlated_normal(seed, count):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(count)
    y = 0.5 * rng.standard_normal(count) + 0.3 * x
    return x, y


def bimodal(seed, count):
    rng = np.random.default_rng(seed)
    first = rng.random(count) < 0.4
    x = np.where(first, rng.normal(-1.5, 0.4, count), rng.normal(1.0, 0.8, count))
    y = np.where(first, rng.normal(2.0, 0.6, count), rng.normal(-0.5, 0.5, count))
    return x, y


@pytest.mark.parametrize(
    "sample, n, lo, hi",
    [
        (correlated_normal(1, 1000), 256, [-5.0, -5.1], [5.0, 4.9]),
        (bimodal(2, 500), 128, [-4.3, -2.9], [4.1, 4.4]),
        (correlated_normal(3, 200), 32, [-4.2, -3.3], [3.9, 3.7]),
        # A box that cuts the sample: outside points are dropped but still counted in N.
        (bimodal(4, 800), 64, [-2.0, -1.5], [2.5, 3.0]),
    ],
)
def test_kde2d_matches_kde_diffusion(kde_eval, monkeypatch, sample, n, lo, hi):
    x, y = sample
    ref_density, _, ref_bw = tight_kde2d(monkeypatch, x, y, n, ((lo[0], hi[0]), (lo[1], hi[1])))
    rust = rust_kde2d(kde_eval, np.c_[x, y], n, lo, hi)
    assert max_rel(rust["bandwidth"], ref_bw) < REL
    rel, absolute = compare_density(rust["density"], ref_density)
    assert rel < REL and absolute < REL
    # The Matlab mesh, not kde_diffusion's left bin edges.
    np.testing.assert_allclose(rust["x_mesh"], lo[0] + np.arange(n) * (hi[0] - lo[0]) / (n - 1))
    np.testing.assert_allclose(rust["y_mesh"], lo[1] + np.arange(n) * (hi[1] - lo[1]) / (n - 1))
    inside = np.mean((x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]))
    cell = (hi[0] - lo[0]) * (hi[1] - lo[1]) / n**2
    assert abs(rust["density"].sum() * cell - inside) < 1e-12


def test_kde2d_agrees_with_stock_kde_diffusion_to_its_solver_tolerance(kde_eval):
    x, y = correlated_normal(1, 1000)
    lo, hi = [-5.0, -5.1], [5.0, 4.9]
    ref_density, _, ref_bw = kde_diffusion.kde2d(x, y, 256, ((lo[0], hi[0]), (lo[1], hi[1])))
    rust = rust_kde2d(kde_eval, np.c_[x, y], 256, lo, hi)
    assert max_rel(rust["bandwidth"], ref_bw) < 1e-8
    rel, _ = compare_density(rust["density"], ref_density)
    assert rel < 1e-8


def collapse_lattice():
    """The KDE reference's 11 × 11 lattice with a success bump peaking at (0.4, −2)."""
    points, _ = lattice_grid([(-2.0, 2.0, 0.4), (-10.0, 10.0, 2.0)])
    x, y = points.T
    s = np.clip(1 - ((x - 0.4) / 1.5) ** 2 - ((y + 2) / 7) ** 2, 0, 1)
    return points, s, [-2.45, -12.1], [2.37, 11.9], [0.4, 2.0]


def pih_lattice():
    """The paper's Peg-in-Hole lattice with a narrow success region, rates in fifths."""
    deg = np.deg2rad
    points, axes = lattice_grid([(-0.03, 0.03, 0.005), (deg(-45.0), deg(45.0), deg(2.0))])
    assert [len(a) for a in axes] == [13, 46]
    x, y = points.T
    s = np.clip(1 - ((x - 0.0035) / 0.012) ** 2 - ((y - deg(5)) / deg(25)) ** 2, 0, 1)
    s = np.round(s * 5) / 5
    return points, s, [-0.035, deg(-47.0)], [0.0355, deg(47.5)], [0.005, deg(2.0)]


@pytest.mark.parametrize(
    "case, trials, collapsed",
    [
        (collapse_lattice, 5, False),
        (collapse_lattice, 100, True),  # ≈ 2000 replicates: only the lattice root is left
        (pih_lattice, 1, False),
        (pih_lattice, 5, True),  # one point per success already collapses on this region
    ],
)
def test_replicated_lattice_matches_kde_diffusion(kde_eval, monkeypatch, case, trials, collapsed):
    points, s, lo, hi, step = case()
    n = 256
    assert_off_bin_edges(points, n, lo, hi)
    counts = np.round(s * trials).astype(int)
    replicated = np.repeat(points, counts, axis=0)
    ref_density, _, ref_bw = tight_kde2d(
        monkeypatch, replicated[:, 0], replicated[:, 1], n, ((lo[0], hi[0]), (lo[1], hi[1]))
    )
    reply = kde_eval(
        {
            "op": "kde2d_weighted",
            "data": points.tolist(),
            "weights": s.tolist(),
            "n": n,
            "min_xy": lo,
            "max_xy": hi,
            "options": {
                "weighting": {"kind": "replicate", "trials": trials},
                "lattice_step": step,
            },
        }
    )
    kde = reply["kde"]
    assert kde["sample_size"] == len(replicated)
    assert max_rel(kde["bandwidth"], ref_bw) < REL
    rel, absolute = compare_density(np.asarray(kde["density"]).reshape(n, n), ref_density)
    assert rel < REL and absolute < REL
    # The collapse flag agrees with the reference's own bandwidth.
    assert reply["collapsed"] == bool(np.any(ref_bw / np.asarray(step) < 0.5)) == collapsed


def test_equal_weight_histogram_matches_kde_diffusion(kde_eval, monkeypatch):
    # With equal weights every effective-N rule gives N = #rows, i.e. plain kde2d.
    x, y = bimodal(5, 400)
    lo, hi = [-4.1, -3.2], [4.4, 4.3]
    ref_density, _, ref_bw = tight_kde2d(monkeypatch, x, y, 64, ((lo[0], hi[0]), (lo[1], hi[1])))
    for effective_n in ["count", "kish", "unique"]:
        reply = kde_eval(
            {
                "op": "kde2d_weighted",
                "data": np.c_[x, y].tolist(),
                "weights": [0.3] * len(x),
                "n": 64,
                "min_xy": lo,
                "max_xy": hi,
                "options": {
                    "weighting": {"kind": "weighted_histogram", "effective_n": effective_n}
                },
            }
        )
        assert reply["bandwidth_in_steps"] is None and reply["collapsed"] is False
        assert max_rel(reply["kde"]["bandwidth"], ref_bw) < REL
        rel, _ = compare_density(np.asarray(reply["kde"]["density"]).reshape(64, 64), ref_density)
        assert rel < REL


def test_kde2d_fails_where_kde_diffusion_fails(kde_eval):
    # kde_diffusion's own failure case: five collinear points.
    s = np.array([0.1, 0.2, 0.35, 0.5, 0.9])
    with pytest.raises(ValueError, match="did not converge"):
        kde_diffusion.kde2d(s, s, 16, ((-0.1, 1.1), (-0.1, 1.1)))
    status, reply = kde_eval(
        {
            "op": "kde2d",
            "data": np.c_[s, s].tolist(),
            "n": 16,
            "min_xy": [-0.1, -0.1],
            "max_xy": [1.1, 1.1],
        },
        expect_ok=False,
    )
    assert status == 2 and "did not converge" in reply["error"]
