"""Arrays in and out: shapes, DOF order, units and dtypes; views of the result's
memory (no copy, read-only) that stay valid after the result object is dropped;
the model's matrices against the model file's definition.
"""
import gc
import math

import numpy as np
import pytest

import whirl

N = 15  # DOFs of the bundled brake
DOFS = ["xs", "ths", "pss", "phis", "xr", "thr", "psr", "yb", "thb", "zb", "psb", "ya", "tha", "za", "psa"]


def is_view(a):
    """A numpy array that does not own its memory and cannot be written."""
    return isinstance(a, np.ndarray) and not a.flags.owndata and not a.flags.writeable


def test_model_arrays(brake):
    assert brake.dof_names == DOFS
    assert [d.unit for d in brake.dofs][:4] == ["m", "rad", "rad", "rad"]
    M, C, K, F = brake.mass_matrix, brake.damping, brake.stiffness, brake.load
    assert M.shape == C.shape == K.shape == (N, N) and F.shape == (N,)
    p = brake.parameters
    # The diagonal of M is each DOF's inertia parameter, in DOF order.
    assert M[0, 0] == p["ms"].value and M[3, 3] == p["I_phis"].value and M[7, 7] == p["mb"].value
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0
    assert p["P"].unit == "Pa" and p["mu"].unit == "-" and p["K1"].unit == "N/m^3"
    assert "pressure" in p["P"].description
    # Setting the pressure scales the static load (F = P times the piston area).
    F2 = brake.with_parameters(P=2 * p["P"].value).load
    assert np.allclose(F2, 2 * F, rtol=1e-15, atol=0)
    system = brake.assemble()
    q = np.linspace(-1e-5, 1e-5, N)
    # The tangent stiffness against finite differences of the non-linear force.
    h = 1e-9
    J = np.column_stack([(system.nonlinear_force(q + h * e) - system.nonlinear_force(q - h * e)) / (2 * h)
                         for e in np.eye(N)])
    assert np.allclose(system.tangent_stiffness(q), K - J, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    A = system.state_matrix(q)
    assert A.shape == (2 * N, 2 * N) and np.array_equal(A[:N, N:], np.eye(N))


def test_hopf_arrays(brake):
    h = whirl.hopf(brake)
    assert h.equilibrium.shape == (N,) and h.right_eigenvector.shape == (2 * N,)
    assert h.right_eigenvector.dtype == np.complex128
    assert is_view(h.equilibrium) and is_view(h.right_eigenvector)
    assert math.isclose(h.frequency_hz, h.omega_rad_s / (2 * math.pi), rel_tol=1e-15)
    # phi is an eigenvector of the state matrix at p0 with eigenvalue i omega0.
    A = brake.with_parameters(mu=h.critical_value).assemble().state_matrix(h.equilibrium)
    phi = h.right_eigenvector
    assert np.linalg.norm(A @ phi - 1j * h.omega_rad_s * phi) < 1e-8 * np.linalg.norm(A) * np.linalg.norm(phi)
    d = h.to_dict()
    assert list(d["equilibrium"]) == h.dof_names == DOFS
    assert [d["equilibrium"][n] for n in DOFS] == h.equilibrium.tolist()
    # The critical eigenvalue's condition number (docs/method.md section 4) from the arrays:
    # u = phi's displacements, w = M^-H psi's velocities, Q' = 2 lambda M + C.
    system = brake.with_parameters(mu=h.critical_value).assemble()
    M, C, Kt = brake.mass_matrix, brake.damping, system.tangent_stiffness(h.equilibrium)
    lam, u, w = 1j * h.omega_rad_s, phi[:N], h.left_eigenvector[N:] / np.diag(M)
    weight = [math.sqrt(np.linalg.norm(X, 1) * np.linalg.norm(X, np.inf)) for X in (M, C, Kt)]
    kappa = ((abs(lam) ** 2 * weight[0] + abs(lam) * weight[1] + weight[2]) * np.linalg.norm(w) * np.linalg.norm(u)
             / (abs(lam) * abs(np.vdot(w, (2 * lam * M + C) @ u))))
    assert math.isclose(h.eigenvalue_condition, kappa, rel_tol=1e-6) and d["eigenvalue_condition"] == h.eigenvalue_condition
    assert 0 < h.critical_value_error < 1e-10 and h.coalescence < 1e-5


def test_view_outlives_the_result(brake):
    c = whirl.limit_cycle(brake)
    x = c.displacements
    expected = x.copy()
    del c
    gc.collect()
    assert np.array_equal(x, expected)  # the view keeps the result alive
    with pytest.raises(ValueError):
        x[0, 0] = 1.0


def test_eigen_arrays(brake):
    r = whirl.eigen(brake.with_parameters(mu=0.45))
    modes = len(r.modes)
    assert r.eigenvalues.shape == (modes,) and r.mode_shapes.shape == (N, modes)
    assert r.state_matrix.shape == (2 * N, 2 * N)
    for k, m in enumerate(r.modes):
        assert r.eigenvalues[k] == m.eigenvalue
        assert np.array_equal(r.mode_shapes[:, k], m.state_vector[:N])
        v = m.state_vector
        assert np.linalg.norm(r.state_matrix @ v - m.eigenvalue * v) < 1e-7 * np.linalg.norm(r.state_matrix)
    assert r.unstable_modes == int(np.sum(r.eigenvalues.real > 0)) >= 1
    assert [m["frequency_hz"] for m in r.to_dict()["modes"]] == [m.frequency_hz for m in r.modes]


def test_sweep_and_map_arrays(brake):
    s = whirl.sweep(brake, steps=7, to=0.6)
    assert s.values.shape == (7,) and is_view(s.values) and s.values[-1] == 0.6
    assert s.eigenvalues.shape == (7, len(s.branch_dofs))
    d = s.to_dict()
    for b, branch in enumerate(d["branches"]):
        assert branch["real_part"] == s.real_parts[:, b].tolist()
        assert branch["frequency_hz"] == s.frequencies_hz[:, b].tolist()
    m = whirl.map(brake, x_steps=6, y_steps=4)
    assert m.x.shape == (6,) and m.y.shape == (4,) and m.max_real_part.shape == (4, 6)
    assert is_view(m.x) and is_view(m.max_real_part)
    assert m.to_dict()["max_real_part"] == m.max_real_part.tolist()  # rows over y
    assert np.array_equal(m.stable, m.max_real_part < 0)
    for curve in m.boundary:
        assert curve.ndim == 2 and curve.shape[1] == 3


def test_limit_cycle_arrays(brake):
    c = whirl.limit_cycle(brake, mu_factor=1.1)
    samples = c.times_s.shape[0]
    assert c.displacements.shape == c.velocities.shape == (samples, N)
    assert c.harmonic_amplitudes.shape == (N, c.harmonics + 1)
    assert c.dof_names == DOFS
    # Half peak-to-peak of the sampled period, DOF by DOF (the result's own measure
    # refines the peaks, so the samples' is a lower bound within the sampling error).
    sampled = (c.displacements.max(axis=0) - c.displacements.min(axis=0)) / 2
    assert np.all(sampled <= c.half_peak_to_peak * (1 + 1e-12))
    assert np.allclose(sampled, c.half_peak_to_peak, rtol=2e-3)
    assert math.isclose(c.times_s[-1] + c.times_s[1] - c.times_s[0], 1 / c.frequency_hz, rel_tol=1e-9)
    d = c.to_dict()
    assert list(d["half_peak_to_peak"].values()) == c.half_peak_to_peak.tolist()
    assert d["harmonic_amplitudes"]["xs"] == c.harmonic_amplitudes[0].tolist()


def test_simulation_arrays(brake):
    s = whirl.simulate(brake, mu_factor=1.1, method="rk4", t_end=0.2)
    assert s.states.shape == (s.times_s.shape[0], 2 * N)
    assert is_view(s.displacements) and is_view(s.velocities) and is_view(s.states)
    assert np.array_equal(s.displacements, s.states[:, :N]) and np.array_equal(s.velocities, s.states[:, N:])
    assert np.shares_memory(s.displacements, s.states)
    steps = np.diff(s.times_s)
    dt = steps[0]
    assert np.allclose(steps, dt, rtol=1e-9, atol=0) and s.t_final_s == pytest.approx(0.2, rel=1e-12)
    assert 0 <= s.t_final_s - s.times_s[-1] < dt * (1 + 1e-9)  # uniform samples up to t_end
    # The velocity is the time derivative of the displacement (central differences).
    dx = (s.displacements[2:, 0] - s.displacements[:-2, 0]) / (2 * dt)
    assert np.allclose(dx, s.velocities[1:-1, 0], atol=1e-3 * np.abs(s.velocities[:, 0]).max())


def test_branch_arrays(brake):
    seen = []
    b = whirl.branch(brake, to_factor=1.02, harmonics=3, no_checks=True, progress=seen.append)
    n = len(b.points)
    assert [p.value for p in seen] == b.values.tolist()  # the progress callback got every point
    assert b.values.shape == (n,) and b.half_peak_to_peak.shape == (n, N) and b.stable.dtype == bool
    for k, p in enumerate(b.points):
        assert b.values[k] == p.value and b.stable[k] == p.stable
        assert np.array_equal(b.half_peak_to_peak[k], p.half_peak_to_peak)
    assert b.values[0] > b.critical_value and b.values[-1] == pytest.approx(1.02 * b.critical_value)
