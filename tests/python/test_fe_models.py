"""The sparse path and the reduction of FE models (docs/fe-models.md) from Python, on the
generator's smallest FE brake (scripts/fe_brake.py --dofs 1000: 1077 DOFs, built once):
the module runs the library functions the CLI runs (whirl/commands.hpp), so its to_dict()
is exactly the object `whirl COMMAND --json` prints, dofs and linear_solver included. The
brake's mass is consistent (not diagonal), so its dense path is refused, by both; the dense
path, an independent computation, is checked against the sparse one on an FE model with a
diagonal mass: the two-DOF model's matrices written as Matrix Market files.
"""
import subprocess

import numpy as np
import pytest

import whirl
from conftest import SOURCE, cli_json, first_difference, run_cli, without_timings
from test_cli_agreement import cli_args

PYTHON = "/usr/bin/python3"


@pytest.fixture(scope="module")
def fe_brake(tmp_path_factory):
    """The model file of the smallest generated FE brake."""
    d = tmp_path_factory.mktemp("fe_brake")
    subprocess.run([PYTHON, f"{SOURCE}/scripts/fe_brake.py", "--dofs", "1000", "--out", str(d)], check=True,
                   capture_output=True, timeout=600)
    return str(d / "model.toml")


def write_matrix_model(tmp_path_factory, two_dof, springs, law=(0.0, 0.0, 0.5)):
    """The two-DOF model as an FE model: M, C, K(mu = 0) and the friction stiffness
    K(1) - K(0) in Matrix Market files (whirl's own numbers of the typed model), with a
    polynomial spring `law` on each DOF (the typed model's cubic) or without a non-linear
    element."""
    scipy_io = pytest.importorskip("scipy.io")
    import scipy.sparse as sp

    d = tmp_path_factory.mktemp("matrix_model")
    k0, k1 = (two_dof.with_parameters(mu=mu).stiffness for mu in (0.0, 1.0))
    for name, a in (("m", two_dof.mass_matrix), ("c", two_dof.damping), ("k0", k0), ("kf", k1 - k0)):
        scipy_io.mmwrite(str(d / f"{name}.mtx"), sp.coo_matrix(np.asarray(a)))
    (d / "dofs.dof").write_text("1.1\n2.1\n")
    (d / "model.toml").write_text(f'[parameters]\nmu = {two_dof.parameter("mu")!r}\n[matrices]\n'
                                  'format = "matrix-market"\ndofs = "dofs.dof"\nmass = "m.mtx"\ndamping = "c.mtx"\n'
                                  'stiffness = "k0.mtx"\nfriction_stiffness = "kf.mtx"\nfriction = "mu"\n' +
                                  "".join(f'[[polynomial_spring]]\ndofs = ["{dof}"]\nlaw = {list(law)}\n'
                                          for dof in ("1.1", "2.1") if springs))
    return str(d / "model.toml")


@pytest.fixture(scope="module")
def matrix_model(tmp_path_factory, two_dof):
    return write_matrix_model(tmp_path_factory, two_dof, springs=True)


def test_sparse_hopf_without_elements_finds_the_crossing(tmp_path_factory, two_dof, capfd):
    """The scan's reduction of this model has one mode (no load, no contact pair: no static
    shape, no residual mode) and never crosses; the full model's band at the ends of the
    range then disagrees with it, and the full scan finds the typed model's crossing. (It
    reported "no crossing" before; and CHOLMOD was asked for a solve without columns.)"""
    model = write_matrix_model(tmp_path_factory, two_dof, springs=False)
    sparse = whirl.hopf(model, band_max_hz=1)
    assert sparse.linear_solver == "sparse"
    assert sparse.critical_value == pytest.approx(whirl.hopf(two_dof).critical_value, rel=1e-6)
    assert "CHOLMOD" not in capfd.readouterr().err


@pytest.mark.filterwarnings("ignore:the reduced model is out of its depth:whirl.AccuracyWarning")
def test_sparse_normal_form_is_the_dense_centre_manifolds(tmp_path_factory, two_dof):
    """The sparse path's first Lyapunov coefficient (Kuznetsov's formula on the full system,
    sparse solves) equals the dense centre manifold's (the reduced series at p0), quadratic
    and cubic springs both: the complex c1 and the criticality."""
    model = write_matrix_model(tmp_path_factory, two_dof, springs=True, law=(0.0, 0.3, 0.5))
    sparse = whirl.hopf(model, band_max_hz=1)
    chain = whirl.limit_cycle(model, linear_solver="dense", method="reduced")
    assert sparse.lyapunov.c1 == pytest.approx(chain.lyapunov.c1, rel=1e-6)
    assert sparse.to_dict()["criticality"] == chain.criticality == "supercritical"
    assert whirl.hopf(model, linear_solver="dense").lyapunov is None


@pytest.fixture(scope="module")
def cycle_check_brake(tmp_path_factory):
    """The smallest FE brake of the cycle-check variant, whose first crossing over all
    frequencies (15.4 kHz) is isolated: the reductions' centre manifold exists there."""
    d = tmp_path_factory.mktemp("cycle_check")
    subprocess.run([PYTHON, f"{SOURCE}/scripts/fe_brake.py", "--dofs", "1000", "--variant", "cycle-check", "--out",
                    str(d)], check=True, capture_output=True, timeout=600)
    return str(d / "model.toml")


@pytest.mark.filterwarnings("ignore::whirl.AccuracyWarning")
def test_sparse_normal_form_is_the_limit_of_the_reductions(cycle_check_brake):
    """The full model's normal form (sparse) predicts the small cycle at 1.001 mu0,
    2 |phi_r| sqrt(-dsigma/dmu (mu - mu0) / Re c1) in every full DOF; the reductions' own
    chain (centre manifold, Pade, AFT on 80 and 160 modes with the static modes) converges
    to it: its largest full amplitude within 1 % at 160 modes, closer than at 80."""
    full = whirl.hopf(cycle_check_brake, band_max_hz=25000, band_shifts=8)
    assert full.lyapunov.supercritical
    n = len(full.dof_names)
    phi = np.asarray(full.right_eigenvector)[:n]
    predicted = 2 * np.abs(phi) * np.sqrt(-full.transversality * 1e-3 * full.critical_value / full.lyapunov.c1.real)
    ratio = {}
    for modes in (80, 160):
        cycle = whirl.limit_cycle(cycle_check_brake, modes=modes, static_modes=True, method="reduced", mu_factor=1.001)
        ratio[modes] = cycle.full_half_peak_to_peak.max() / predicted.max()
    assert abs(ratio[160] - 1) < 0.01 and abs(ratio[160] - 1) < abs(ratio[80] - 1), ratio


def same_as_cli(result, *cli_args, expect=0):
    expected = cli_json(*cli_args, "--model", result.model.origin, expect=expect)
    difference = first_difference(without_timings(result.to_dict()), without_timings(expected))
    assert difference is None, difference
    return expected


@pytest.fixture(scope="module")
def hopf_sparse(fe_brake):
    return whirl.hopf(fe_brake)


def test_hopf_sparse_is_the_cli(hopf_sparse):
    expected = same_as_cli(hopf_sparse, "hopf")
    assert hopf_sparse.linear_solver == expected["linear_solver"] == "sparse"
    assert hopf_sparse.dofs == expected["dofs"] == 1077
    assert hopf_sparse.critical_value == pytest.approx(expected["critical_value"], rel=1e-10)
    assert hopf_sparse.lyapunov.l1 == expected["lyapunov_coefficient"]  # the full model's normal form


def test_dense_path_refused_as_by_the_cli(fe_brake):
    cli = run_cli("hopf", "--model", fe_brake, "--linear-solver", "dense", "-q", expect=2)
    with pytest.raises(ValueError, match="the mass matrix is not diagonal") as refused:
        whirl.hopf(fe_brake, linear_solver="dense")
    assert cli.stderr.strip() == f"whirl hopf: {refused.value}"


def test_dense_path_agrees_with_the_sparse_one(matrix_model, two_dof):
    sparse = whirl.hopf(matrix_model, band_max_hz=1)
    dense = whirl.hopf(matrix_model, linear_solver="dense")
    assert (sparse.linear_solver, dense.linear_solver, dense.to_dict()["linear_solver"]) == ("sparse", "dense", "dense")
    assert dense.dofs == sparse.dofs == 2
    assert dense.critical_value == pytest.approx(sparse.critical_value, rel=1e-6)
    assert dense.critical_value == pytest.approx(whirl.hopf(two_dof).critical_value, rel=1e-6)
    same_as_cli(sparse, "hopf", "--band-max-hz", "1")


def test_eigen_and_equilibrium_sparse_are_the_cli(fe_brake):
    eigen = whirl.eigen(fe_brake, band_max_hz=8000)
    same_as_cli(eigen, "eigen", "--band-max-hz", "8000")
    assert eigen.linear_solver == "sparse" and eigen.state_matrix is None and eigen.mode_shapes.shape[0] == 1077
    equilibrium = whirl.equilibrium(fe_brake)
    same_as_cli(equilibrium, "equilibrium")
    assert equilibrium.linear_solver == "sparse" and equilibrium.system is None
    assert len(equilibrium.dof_names) == equilibrium.q.shape[0] == 1077


def test_limit_cycle_of_the_reduction_is_the_cli(fe_brake):
    # At 1.2 MPa the reduction's Hopf point is supercritical (at 1 MPa subcritical: no cycle
    # at 1.05 mu0; tests/cli/test_fe.py study_of_reductions); H = 3 keeps it to a second.
    model = whirl.load_model(fe_brake).with_parameters(P=1.2e6)
    with pytest.warns(whirl.AccuracyWarning, match="the discs separate on the cycle"):  # as the CLI's stderr
        cycle = whirl.limit_cycle(model, modes=10, static_modes=True, harmonics=3, mu_factor=1.05)
    expected = same_as_cli(cycle, "limit-cycle", "--set", "P=1200000.0", "--modes", "10", "--static-modes", "-H", "3",
                           "--mu-factor", "1.05")
    assert cycle.ok and cycle.linear_solver == "sparse" and cycle.dofs == 1077
    assert expected["reduction"]["modes"] == 10 and expected["reduction"]["static_modes"] > 0
    assert cycle.full_half_peak_to_peak.shape == (1077,) and len(cycle.full_dof_names) == 1077
    assert cycle.full_half_peak_to_peak.max() == expected["physical"]["half_peak_to_peak"]["max_abs"]
    hopf = whirl.hopf(model, modes=10, static_modes=True)  # its Hopf point, on the same path
    assert hopf.linear_solver == "sparse" and hopf.critical_value == expected["critical_value"]
    with pytest.raises(ValueError, match="--modes reduces the model on the sparse path"):
        whirl.hopf(model, modes=10, linear_solver="dense")


def test_limit_cycle_on_the_dense_path_is_the_whole_models(matrix_model, two_dof):
    """linear_solver='dense' on a model with [matrices] runs the harmonic balance of the whole
    model, as on the typed model it was written from, and says so. (It reduced the model on
    the sparse path whatever was chosen.)"""
    args = {"harmonics": 3, "mu_factor": 1.05}
    dense = whirl.limit_cycle(matrix_model, linear_solver="dense", **args)
    typed = whirl.limit_cycle(two_dof, **args)
    assert dense.linear_solver == "dense" and dense.dof_names == ["1.1", "2.1"]  # not the reduction's z1...
    assert dense.critical_value == pytest.approx(typed.critical_value, rel=1e-6)
    np.testing.assert_allclose(dense.half_peak_to_peak, typed.half_peak_to_peak, rtol=1e-5)
    same_as_cli(dense, "limit-cycle", "--linear-solver", "dense", "-H", "3", "--mu-factor", "1.05")
    branch = whirl.branch(matrix_model, linear_solver="dense", harmonics=3, to_factor=1.05, no_checks=True)
    assert branch.linear_solver == "dense" and branch.half_peak_to_peak.shape[1] == 2
    with pytest.raises(ValueError, match="a reduction needs"):  # the sparse path (auto) reduces: not with typed springs
        whirl.branch(matrix_model, harmonics=3, to_factor=1.05, no_checks=True)


@pytest.mark.filterwarnings("ignore:the discs separate:whirl.AccuracyWarning")  # the cycle at 1.2 MPa
def test_sparse_cycles_of_a_lumped_model_are_refused_as_by_the_cli(two_dof):
    """limit_cycle, branch and study on the sparse path run on a reduction, which a lumped
    model does not have: refused, saying so and what to do (limit_cycle ran the dense
    harmonic balance whatever was chosen; later the reduction's own error said nothing of
    the choice)."""
    cli = run_cli("limit-cycle", "--model", "two-dof-mode-coupling", "--linear-solver", "sparse", "-q", expect=2)
    for function in ("limit_cycle", "branch", "study"):
        with pytest.raises(ValueError, match="a lumped model's cycles are computed on the dense path") as refused:
            getattr(whirl, function)(two_dof, linear_solver="sparse", **({"parameter": "kc", "values": [1.0]}
                                                                          if function == "study" else {}))
    assert cli.stderr.strip() == f"whirl limit-cycle: {refused.value}"
    # hopf(modes=...) on a lumped model: the reduction's own reason, not the dense path's refusal
    with pytest.raises(ValueError, match="a reduction needs a model whose linear part is"):
        whirl.hopf(two_dof, modes=1)


def test_study_of_an_fe_model_is_the_cli(fe_brake):
    """study() on an FE model: at each pressure the reduction made there (its Hopf point and
    cycle, those of hopf(modes=...) and limit_cycle(modes=...) at that pressure) and the full
    model's own Hopf point (that of hopf() at that pressure), as `whirl study --json`."""
    reduced = {"modes": 10, "harmonics": 3, "mu_factor": 1.05}
    study = whirl.study(fe_brake, parameter="P", values=[1e6, 1.2e6], no_reduced=True, raise_on_failure=False,
                        **reduced)
    same_as_cli(study, "study", "-p", "P", "--values", "1e6,1.2e6", "--no-reduced", "--modes", "10", "-H", "3",
                "--mu-factor", "1.05", expect=3)  # 1 MPa: the reduction's Hopf point is subcritical, no cycle
    assert study.fe and study.linear_solver == "sparse" and len(study.dof_names) == 1077
    for point in study.points:
        at = whirl.load_model(fe_brake).with_parameters(P=point.value)
        assert point.full_hopf.critical_value == pytest.approx(whirl.hopf(at).critical_value, rel=1e-10)
        assert point.full_hopf.linear_solver == "sparse" and point.hopf.dof_names == [f"z{i}" for i in range(1, 12)]
        assert point.reduction_coordinates == 11
        assert point.hopf.critical_value == pytest.approx(whirl.hopf(at, modes=10).critical_value, rel=1e-12)
        cycle = whirl.limit_cycle(at, raise_on_failure=False, **reduced)
        assert (point.cycle.status, point.full_cycle_half_peak_to_peak is None) == (cycle.status, not cycle.ok)
        if cycle.ok:
            np.testing.assert_allclose(point.full_cycle_half_peak_to_peak, cycle.full_half_peak_to_peak, rtol=1e-9)
    assert [p.cycle.ok for p in study.points] == [False, True]


def test_stages_of_a_sparse_run_reach_stage(fe_brake):
    """`stage` receives the stage lines the CLI prints on stderr, in order; an exception it
    raises stops the run and is raised."""
    lines = []
    whirl.hopf(fe_brake, stage=lines.append)
    cli = run_cli("hopf", "--model", fe_brake).stderr.splitlines()
    assert lines and [f"whirl: {line}" for line in lines] == cli
    assert any(line.startswith("band: shift") for line in lines)

    def stop_at_the_band(line):
        if line.startswith("band:"):
            raise KeyboardInterrupt(line)

    with pytest.raises(KeyboardInterrupt, match="band: shift 1/"):
        whirl.hopf(fe_brake, stage=stop_at_the_band)
    with pytest.raises(TypeError, match="stage must be callable"):
        whirl.eigen(fe_brake, stage="loud")


@pytest.mark.parametrize("function,kwargs", [
    ("sweep", {"steps": 3, "from_": 0.55, "to": 0.65, "band_max_hz": 8000}),
    ("branch", {"modes": 10, "harmonics": 3, "to_factor": 1.05, "no_checks": True}),
    ("simulate", {"t_end": 0.0005, "band_max_hz": 8000, "dofs": ["4.1", "4.2"]}),
])
@pytest.mark.filterwarnings("ignore:the discs separate:whirl.AccuracyWarning")  # simulate: the CLI's warning
def test_sweep_branch_simulate_are_the_cli(fe_brake, function, kwargs):
    result = getattr(whirl, function)(fe_brake, **kwargs)
    expected = same_as_cli(result, function, *cli_args(kwargs))
    assert result.linear_solver == expected["linear_solver"] == "sparse" and result.dofs == 1077
    if function == "simulate":  # the DOFs asked for are those recorded
        assert result.dof_names == ["4.1", "4.2"]
    if function == "branch":  # the amplitudes of the full DOFs, whose largest the JSON gives per point
        assert result.half_peak_to_peak.shape == (len(result.points), 1077) and len(result.amplitude_dofs) == 1077
        largest = [p["half_peak_to_peak"] for p in expected["physical"]["largest_half_peak_to_peak"]]
        assert list(result.half_peak_to_peak.max(axis=1)) == largest


def test_bad_path_values_are_value_errors(fe_brake, two_dof):
    with pytest.raises(ValueError, match=r"linear_solver must be 'auto', 'dense' or 'sparse', got 'umfpack'"):
        whirl.hopf(fe_brake, linear_solver="umfpack")
    with pytest.raises(ValueError, match="linear_solver"):
        whirl.eigen(two_dof, linear_solver="Sparse")
    with pytest.raises(TypeError, match="band_max_hz expects float"):
        whirl.eigen(fe_brake, band_max_hz="high")
    with pytest.raises(ValueError, match="--nonlinear needs the dense path"):  # the CLI's refusal, word for word
        whirl.map(fe_brake, nonlinear=True, x_steps=2, y_steps=2)


def test_lumped_model_on_the_sparse_path_is_the_cli(two_dof):
    # The CLI takes --linear-solver sparse on a lumped model (its sparse form): so does the module.
    h = whirl.hopf(two_dof, linear_solver="sparse", band_max_hz=1)
    expected = cli_json("hopf", "--model", "two-dof-mode-coupling", "--linear-solver", "sparse", "--band-max-hz", "1")
    assert first_difference(h.to_dict(), expected) is None
    assert h.linear_solver == "sparse" and h.dofs == 2


def test_a_reduction_of_an_indefinite_stiffness_is_refused(tmp_path):
    """The reduction's modes come from a Cholesky factor of the symmetric stiffness (CHOLMOD):
    a stiffness that is not positive definite is an error that says so, not modes of it."""
    scipy_io = pytest.importorskip("scipy.io")
    import scipy.sparse as sp
    for name, a in (("m", [[1.0, 0.0], [0.0, 1.0]]), ("k", [[2.0, 0.0], [0.0, -1.0]])):
        scipy_io.mmwrite(str(tmp_path / f"{name}.mtx"), sp.coo_matrix(np.array(a)), symmetry="symmetric")
    (tmp_path / "dofs.dof").write_text("1.1\n2.1\n")
    (tmp_path / "model.toml").write_text('[parameters]\nmu = 0.5\n[matrices]\nformat = "matrix-market"\n'
                                         'dofs = "dofs.dof"\nmass = "m.mtx"\nstiffness = "k.mtx"\n')
    with pytest.raises(Exception, match="not positive definite"):
        whirl.hopf(str(tmp_path / "model.toml"), modes=1)


def test_import_keeps_the_sparse_factorisations_in_the_heap():
    """The module sets glibc's allocator as the CLI does (whirl/heap.hpp): a block of a sparse
    LU's size is taken from the heap, not mapped afresh (its pages then faulted in at every LU:
    the 10^4-DOF Hopf search had 276,000 page faults from Python against 60,000 from the CLI)."""
    import ctypes

    class Mallinfo2(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in
                    ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks",
                     "keepcost")]

    libc = ctypes.CDLL("libc.so.6")
    libc.mallinfo2.restype = Mallinfo2
    libc.malloc.restype = ctypes.c_void_p
    mapped = libc.mallinfo2().hblks
    block = libc.malloc(64 << 20)
    after = libc.mallinfo2().hblks
    libc.free(ctypes.c_void_p(block))
    assert block and after == mapped
