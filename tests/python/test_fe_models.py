"""The sparse path and the reduction of FE models (docs/fe-models.md) from Python, on the
generator's smallest FE brake (scripts/fe_brake.py --dofs 1000: 1077 DOFs, built once):
the module runs the library functions the CLI runs (whirl/commands.hpp), so its to_dict()
is exactly the object `whirl COMMAND --json` prints, dofs and linear_solver included; the
dense path, an independent computation, gives the same Hopf point.
"""
import subprocess

import pytest

import whirl
from conftest import SOURCE, cli_json, first_difference, without_timings

PYTHON = "/usr/bin/python3"


@pytest.fixture(scope="module")
def fe_brake(tmp_path_factory):
    """The model file of the smallest generated FE brake."""
    d = tmp_path_factory.mktemp("fe_brake")
    subprocess.run([PYTHON, f"{SOURCE}/scripts/fe_brake.py", "--dofs", "1000", "--out", str(d)], check=True,
                   capture_output=True, timeout=600)
    return str(d / "model.toml")


def same_as_cli(result, *cli_args):
    expected = cli_json(*cli_args, "--model", result.model.origin())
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


def test_hopf_dense_agrees(fe_brake, hopf_sparse):
    dense = whirl.hopf(fe_brake, linear_solver="dense")
    assert dense.linear_solver == dense.to_dict()["linear_solver"] == "dense"
    assert dense.critical_value == pytest.approx(hopf_sparse.critical_value, rel=1e-6)


def test_eigen_and_equilibrium_sparse_are_the_cli(fe_brake):
    eigen = whirl.eigen(fe_brake, band_max_hz=8000)
    same_as_cli(eigen, "eigen", "--band-max-hz", "8000")
    assert eigen.linear_solver == "sparse" and eigen.state_matrix is None and eigen.mode_shapes.shape[0] == 1077
    equilibrium = whirl.equilibrium(fe_brake)
    same_as_cli(equilibrium, "equilibrium")
    assert equilibrium.linear_solver == "sparse" and equilibrium.system is None
    assert len(equilibrium.dof_names) == equilibrium.q.shape[0] == 1077


def test_limit_cycle_of_the_reduction_is_the_cli(fe_brake):
    cycle = whirl.limit_cycle(fe_brake, modes=10, static_modes=True, harmonics=3)
    expected = same_as_cli(cycle, "limit-cycle", "--modes", "10", "--static-modes", "-H", "3")
    assert cycle.linear_solver == "sparse" and expected["reduction"]["modes"] == 10
    assert cycle.full_half_peak_to_peak.shape == (1077,) and cycle.full_dof_names == whirl.equilibrium(
        fe_brake, linear_solver="sparse").dof_names


def test_bad_path_values_are_value_errors(fe_brake, two_dof):
    with pytest.raises(ValueError, match=r"linear_solver must be 'auto', 'dense' or 'sparse', got 'umfpack'"):
        whirl.hopf(fe_brake, linear_solver="umfpack")
    with pytest.raises(ValueError, match="linear_solver"):
        whirl.eigen(two_dof, linear_solver="Sparse")
    with pytest.raises(TypeError, match="band_max_hz expects float"):
        whirl.eigen(fe_brake, band_max_hz="high")
    with pytest.raises(ValueError, match="--nonlinear needs the dense path"):  # the CLI's refusal, word for word
        whirl.stability_map(fe_brake, nonlinear=True, x_steps=2, y_steps=2)
    with pytest.raises(ValueError, match="not studied by the Python module"):
        whirl.study(fe_brake, values=[1e6])


def test_lumped_model_on_the_sparse_path_is_the_cli(two_dof):
    # The CLI takes --linear-solver sparse on a lumped model (its sparse form): so does the module.
    h = whirl.hopf(two_dof, linear_solver="sparse", band_max_hz=1)
    expected = cli_json("hopf", "--model", "two-dof-mode-coupling", "--linear-solver", "sparse", "--band-max-hz", "1")
    assert first_difference(h.to_dict(), expected) is None
    assert h.linear_solver == "sparse" and h.dofs == 2
