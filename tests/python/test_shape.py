"""Chapter 5 from Python: the shape features' bindings, and a contour-servoing run with its log
and figures."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import msmpy

ROOT = Path(__file__).resolve().parents[2]


def circle(w=32, r=0.1, bumps=((2, 0.01), (3, -0.005))):
    t = np.linspace(-np.pi, np.pi, w, endpoint=False) + 0.1
    rho = r + sum(a * np.cos(l * t) for l, a in bumps)
    return np.stack([rho * np.cos(t), rho * np.sin(t), np.zeros(w)], axis=1)


def test_shape_features_from_python():
    x = circle()
    f = msmpy.ContourFourierFeature(list(range(32)), 4)
    s = f.value(x)
    assert s.shape == (11,) and f.dimension() == 11 and f.harmonics == 4
    assert np.allclose(s[:2], 0, atol=1e-12) and np.isclose(s[2], 0.1) and np.isclose(s[5], 0.01)
    assert 0 < f.condition(x) <= 1 and msmpy.PointFeature(2, [0, 1]).condition(x[:2]) == 1
    J = f.jacobian(x)
    assert J.shape == (11, 64)
    # The thesis's closed form (5.14) agrees with the exact derivative on the series itself.
    T = msmpy.contour_fourier_thesis_jacobian(f, x)
    dx = np.zeros(64)
    dx[0::2], dx[1::2] = -x[:, 1], x[:, 0]  # a small rotation keeps the contour on its series, s changes
    assert np.allclose(J @ dx, T @ dx, atol=1e-9)
    rec = f.reconstruct(s, np.arctan2(x[:, 1], x[:, 0]))
    assert np.abs(rec - x).max() < 1e-12
    with pytest.raises(ValueError, match="not star-shaped"):
        f.value(x[[0, 5, 2, 3, 4, 1] + list(range(6, 32))])

    m = msmpy.MomentsFeature(list(range(32)))
    pts = np.random.default_rng(1).normal(size=(32, 3)) * [0.05, 0.08, 0.12]
    s_star = m.target(pts)
    assert s_star.shape == (11,) and np.allclose(s_star[8:], 0)
    m.track(pts)
    centroid, axes, lengths = m.axes(pts)
    assert np.allclose(axes.T @ axes, np.eye(3)) and np.isclose(np.linalg.det(axes), 1)
    assert np.allclose(lengths, s_star[5:8]) and 0 < m.eigen_gap(pts) < 1
    with pytest.raises(ValueError, match="collinear"):
        m.value(np.outer(np.arange(32), [1.0, 2.0, 0.0]))

    sf = msmpy.SphericalFourierFeature(list(range(32)), 1, 1)
    assert sf.dimension() == 4 * 4 - 4
    assert msmpy.hausdorff_distance(pts, pts + [0.003, 0, 0]) == pytest.approx(0.003)
    disc = msmpy.make_disc(0.1, 256)
    assert len(msmpy.contour_nodes(disc, 32)) == 32


def test_a_contour_servoing_run_logs_and_plots_its_shape(tmp_path):
    c = msmpy.load_config(str(ROOT / "examples/fig5_2_disc_contour_fourier_p6.yaml"))
    c.run.duration = 1.5  # the first part of Fig. 5.2: both errors falling
    out = tmp_path / "run"
    s = msmpy.run(c, out, quiet=True)
    assert s["feature"] == "contour_fourier" and s["feature_dimension"] == 15
    assert s["final_feature_error"] < 0.9 * s["initial_feature_error"]
    assert s["final_hausdorff_m"] < s["initial_hausdorff_m"]
    log = msmpy.read_log(out)
    assert log["truth"].shape == (s["periods"], 32, 3)  # every contour point, not the config's 3 defaults
    assert np.all(np.isfinite(log["feature_error"])) and np.all(np.isfinite(log["hausdorff"]))
    assert (
        s["min_feature_condition"] == pytest.approx(log["feature_condition"].min()) and s["min_feature_condition"] > 0.1
    )
    assert log["feature_error"][0] == pytest.approx(s["initial_feature_error"])
    r = subprocess.run([sys.executable, "-m", "msmpy", "plot", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "shape.png").stat().st_size > 0 and (out / "points.png").stat().st_size > 0
    assert not (out / "axes.png").exists()  # 32 per-axis panels would be unreadable

    # The desired shape written as a points file and loaded back (target.mode file): the same
    # s*, so the same first error; and the last measured contour as a new desired shape.
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "shape", str(out), str(tmp_path / "target.xyz"), "--which", "target"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert np.array_equal(msmpy.read_points(str(tmp_path / "target.xyz")), log["target"][-1])
    c.target.mode, c.target.file, c.run.duration = "file", str(tmp_path / "target.xyz"), 0.3
    again = msmpy.run(c, tmp_path / "again", quiet=True)
    assert again["initial_feature_error"] == pytest.approx(s["initial_feature_error"], rel=1e-12)
    assert again["initial_hausdorff_m"] == pytest.approx(s["initial_hausdorff_m"], rel=1e-12)
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "shape", str(out), str(tmp_path / "final.xyz")], capture_output=True, text=True
    )
    assert r.returncode == 0 and "32 points (final)" in r.stdout, r.stderr
    assert np.array_equal(msmpy.read_points(str(tmp_path / "final.xyz")), log["measurement"][-1])
    c.target.file = str(tmp_path / "missing.xyz")
    with pytest.raises(ValueError, match="target.file.*cannot open.*missing.xyz"):
        msmpy.run(c, tmp_path / "missing", quiet=True)


def test_a_mixed_vector_and_an_ill_conditioned_hold_from_python(tmp_path):
    # points+contour_fourier: the centre beside the contour (dim 17 on 12 DOF, rank 12).
    c = msmpy.load_config(str(ROOT / "examples/disc_points_and_contour_fourier.yaml"))
    c.run.duration = 0.6
    s = msmpy.run(c, tmp_path / "mixed", quiet=True)
    assert s["feature"] == "points+contour_fourier" and s["feature_dimension"] == 17
    assert s["tool_dof"] == 12 and s["max_rank"] == 12 and s["min_rank"] == 12
    assert s["final_feature_error"] < s["initial_feature_error"]
    # A limit above the contour fit's condition (0.71 for an even contour): every period held.
    c.safety.min_feature_condition = 0.9
    held = msmpy.run(c, tmp_path / "held", quiet=True)
    assert held["ill_conditioned_periods"] == held["periods"] == held["held_periods"]
    log = msmpy.read_log(tmp_path / "held")
    assert np.all(log["command"] == 0) and np.all(log["feature_condition"] < 0.9)
    assert held["final_feature_error"] == pytest.approx(held["initial_feature_error"])


def test_the_fitted_shapes_drawn_beside_the_points(tmp_path):
    from msmpy.plots import fitted_shape

    # The contour of a 4-harmonic fit passes through points on such a contour.
    x = circle()
    curve = fitted_shape("contour_fourier", x, 4)
    assert curve.shape == (200, 3)
    gap = np.linalg.norm(x[:, None, :] - curve[None, :, :], axis=2).min(axis=1)
    assert gap.max() < 2e-3  # within the curve's sampling (1.6 mm between its points)
    # The ellipsoid of equal moments of points spread evenly over an ellipsoid is that ellipsoid.
    n = 2000
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5**0.5) * k
    u = np.stack([np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z], axis=1)
    semi = np.array([0.05, 0.03, 0.02])
    grid = fitted_shape("moments", u * semi + [0.1, 0.0, 0.2])
    assert grid.shape[0] == 3
    pts = grid.reshape(3, -1).T - [0.1, 0.0, 0.2]
    assert np.allclose(np.sort(np.abs(pts).max(axis=0)), np.sort(semi), rtol=0.02)
    with pytest.raises(ValueError, match="no drawing"):
        fitted_shape("points", x)
    # ... drawn in points.png of a moments run.
    c = msmpy.load_config(str(ROOT / "examples/fig5_11_hemisphere_moments_3_tools.yaml"))
    c.run.duration = 0.3
    msmpy.run(c, tmp_path / "moments", quiet=True)
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "plot", str(tmp_path / "moments")], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "moments" / "points.png").stat().st_size > 0
