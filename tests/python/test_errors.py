"""Errors: ValueError with the CLI's message for invalid input, NotFoundError and
NotConvergedError with the CLI's exit codes 3 and 4 (the result attached), TypeError
for a keyword that is not an option; progress callbacks, a Python exception raised
in one, Ctrl-C, and the GIL released while the library computes.
"""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import whirl
from conftest import SOURCE, cli_json, first_difference, run_cli, without_timings

BAD_TOML = 'dofs = [ { name = "x", inertia = 1.0 }\n[parameters\n'


def cli_message(args, code):
    """The CLI's one-line error for `args` (without the 'whirl COMMAND: ' prefix)."""
    p = run_cli(*args, "-q", expect=code)
    line = p.stderr.strip().splitlines()[-1]
    prefix = f"whirl {args[0]}: "
    assert line.startswith(prefix), line
    return line[len(prefix):]


@pytest.fixture()
def bad_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_TOML)
    return str(path)


# (CLI arguments, the same call in Python)
INVALID = [
    (["hopf", "--set", "foo=1"], lambda b, f: whirl.hopf(b.with_parameters(foo=1))),
    (["hopf", "--set", "F_hyd=3"], lambda b, f: whirl.hopf(b.with_parameters(F_hyd=3))),
    (["hopf", "--parameter", "nope"], lambda b, f: whirl.hopf(b, parameter="nope")),
    (["hopf", "--model", "no-such-model"], lambda b, f: whirl.hopf("no-such-model")),
    (["hopf", "--model", "BAD"], lambda b, f: whirl.hopf(whirl.load_model(f))),
    (["eigen", "--set", "ms=-5"], lambda b, f: whirl.eigen(b.with_parameters(ms=-5))),
    (["simulate", "--method", "euler"], lambda b, f: whirl.simulate(b, method="euler")),
    (["limit-cycle", "--pade", "3-2"], lambda b, f: whirl.limit_cycle(b, pade="3-2")),
    (["limit-cycle", "--method", "magic"], lambda b, f: whirl.limit_cycle(b, method="magic")),
    (["sweep", "--from", "0.3", "--to", "0.3"], lambda b, f: whirl.sweep(b, from_=0.3, to=0.3)),
    (["map", "--x", "mu", "--y", "mu"], lambda b, f: whirl.map(b, x="mu", y="mu")),
    # invalid input found before any solver (these were "not found" or hung)
    (["hopf", "--set", "K_pss=1e308"], lambda b, f: whirl.hopf(b.with_parameters(K_pss=1e308))),
    (["eigen", "--set", "P=-1e6"], lambda b, f: whirl.eigen(b.with_parameters(P=-1e6))),
    (["hopf", "--parameter", "F_hyd"], lambda b, f: whirl.hopf(b, parameter="F_hyd")),
]


@pytest.mark.parametrize("args,call", INVALID, ids=[" ".join(a[:3]) for a, _ in INVALID])
def test_invalid_input_is_value_error_with_the_cli_message(brake, bad_toml, args, call):
    args = [bad_toml if a == "BAD" else a for a in args]
    expected = cli_message(args, 2)
    with pytest.raises(ValueError) as e:
        call(brake, bad_toml)
    assert str(e.value) == expected


def test_arrays_of_the_wrong_size(brake):
    with pytest.raises(ValueError, match="q has 3 entries, the model has 15 DOFs"):
        brake.assemble().nonlinear_force([0.0, 0.0, 0.0])
    with pytest.raises(TypeError):
        brake.assemble().state_matrix("q")


def test_not_found(brake):
    args = ["hopf", "--from", "0.01", "--to", "0.2"]
    expected_message = cli_message(args, 3)
    with pytest.raises(whirl.NotFoundError) as e:
        whirl.hopf(brake, from_=0.01, to=0.2)
    assert str(e.value) == expected_message and "no crossing" in expected_message
    assert isinstance(e.value, whirl.WhirlError) and isinstance(e.value, RuntimeError)
    # The failed result is attached, and it is the CLI's object too.
    assert isinstance(e.value.result, whirl.HopfResult) and e.value.result.status == "not-found"
    expected = cli_json(*args, expect=3)
    assert first_difference(e.value.result.to_dict(), expected) is None
    # raise_on_failure=False returns it instead.
    assert whirl.hopf(brake, from_=0.01, to=0.2, raise_on_failure=False).status == "not-found"


def test_not_converged(brake):
    # Fixed-step RK4 with a step far above the stability limit of the stiff modes.
    args = ["simulate", "--mu-factor", "1.1", "--method", "rk4", "--step", "0.002", "--t-end", "1"]
    expected = cli_json(*args, expect=4)
    with pytest.raises(whirl.NotConvergedError) as e, pytest.warns(whirl.AccuracyWarning, match="separate"):
        whirl.simulate(brake, mu_factor=1.1, method="rk4", step=0.002, t_end=1.0)
    assert e.value.result.status == expected["status"] == "diverged"
    assert str(e.value) == expected["message"]
    assert first_difference(without_timings(e.value.result.to_dict()), without_timings(expected)) is None


def test_reduced_cycle_outside_its_validity_is_not_converged(brake):
    # Order 12 gives metres of amplitude with an invariance residual of 2e4: not an answer.
    with pytest.raises(whirl.NotConvergedError, match="validity") as e, pytest.warns(whirl.AccuracyWarning):
        whirl.limit_cycle(brake, method="reduced", order=12)
    assert e.value.result.status == "diverged"


def test_accuracy_warnings(brake):
    # The CLI's "warning:" lines on stderr are Python warnings, and in the result.
    stderr = run_cli("limit-cycle", "--method", "reduced", "-q").stderr
    with pytest.warns(whirl.AccuracyWarning, match="out of its depth") as record:
        r = whirl.limit_cycle(brake, method="reduced")
    assert [str(w.message) for w in record] == r.diagnostics.warnings
    assert all(f"whirl limit-cycle: warning: {w}" in stderr for w in r.diagnostics.warnings)


def test_keywords_that_are_not_options(brake):
    with pytest.raises(TypeError, match="unexpected keyword argument 'mu_factr'.*mu_factor"):
        whirl.limit_cycle(brake, mu_factr=1.1)
    with pytest.raises(TypeError, match="mu_factor expects float, got str"):
        whirl.limit_cycle(brake, mu_factor="1.1")
    with pytest.raises(TypeError, match="unexpected keyword argument 'progress'"):
        whirl.hopf(brake, progress=print)  # hopf has no progress callback
    with pytest.raises(TypeError, match="missing required keyword argument: 'out'"):
        whirl.report(brake)
    with pytest.raises(TypeError, match="model must be"):
        whirl.hopf(42)


def test_progress_is_called_and_can_stop_the_run(brake):
    calls = []
    whirl.sweep(brake, steps=6, to=0.5, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(k, 6) for k in range(1, 7)]
    rows = []
    whirl.map(brake, x_steps=3, y_steps=5, no_boundary=True, progress=lambda d, t: rows.append(d))
    assert sorted(rows) == [1, 2, 3, 4, 5]  # from the map's worker threads

    def stop(done, total):
        if done == 2:
            raise ZeroDivisionError("stop here")

    seen = []
    with pytest.raises(ZeroDivisionError, match="stop here"):
        whirl.study(brake, values=[1e6, 1.1e6, 1.2e6, 1.3e6], no_cycles=True,
                    progress=lambda d, t: (seen.append(d), stop(d, t)))
    assert seen == [1, 2]  # the study stopped at the exception
    with pytest.raises(ZeroDivisionError):
        whirl.map(brake, x_steps=3, y_steps=3, no_boundary=True, progress=lambda d, t: 1 / 0)


def test_the_gil_is_released(brake):
    done = threading.Event()
    worker = threading.Thread(target=lambda: (whirl.simulate(brake, mu_factor=1.1, method="rk4", t_end=1.0), done.set()))
    worker.start()
    spins = 0
    while not done.is_set() and worker.is_alive():
        spins += 1
    worker.join()
    # With the GIL held for the whole run this thread could not have run at all.
    assert done.is_set() and spins > 10000


def test_ctrl_c_interrupts_a_long_run():
    script = textwrap.dedent("""
        import sys, time, whirl
        brake = whirl.load_model("brake-sinou2004")
        print("start", flush=True)
        t0 = time.monotonic()
        try:
            whirl.simulate(brake, mu_factor=1.1, method="rk4", t_end=1000.0)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", time.monotonic() - t0, flush=True)
        print(whirl.hopf(brake).ok)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    lines = out.split("\n")
    assert lines[0].startswith("interrupted after"), out + err
    assert float(lines[0].split()[-1]) < 10.0  # 1000 s of model time take minutes
    assert lines[1] == "True"  # the module is usable after the interruption


def test_ctrl_c_interrupts_a_sparse_run(tmp_path):
    """A sparse Hopf search (11 s on the 9449-DOF brake, in some twenty stages) checks for
    Ctrl-C at each of its stages, the reduction's steps and the scan on it included; it used
    to run to its end, and Python raised KeyboardInterrupt only then. The run tells its stages
    to `stage`; Ctrl-C is sent when the reduction starts its Lanczos step, and the run must
    stop within two stages of it (the second only when the first ended before the signal
    arrived), whatever the machine's load: no timing."""
    subprocess.run([sys.executable, f"{SOURCE}/scripts/fe_brake.py", "--dofs", "10000", "--out", str(tmp_path)],
                   check=True, capture_output=True, timeout=600)
    script = textwrap.dedent(f"""
        import whirl
        model = whirl.load_model({str(tmp_path / "model.toml")!r})
        try:
            whirl.hopf(model, stage=lambda line: print(line, flush=True))
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        print(whirl.hopf(whirl.load_model("brake-sinou2004")).ok)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ)
    seen = []
    while line := p.stdout.readline():
        seen.append(line.strip())
        if "normal modes" in line:
            p.send_signal(signal.SIGINT)
            break
    rest, err = p.stdout.read().split("\n"), p.stderr.read()  # both pipes are left buffered: no communicate()
    p.wait(timeout=60)
    assert seen[-1].startswith("reduction:"), seen + rest + [err]
    assert "interrupted" in rest, seen + rest + [err]
    assert rest.index("interrupted") <= 2, f"stages after Ctrl-C: {rest}"
    assert rest[rest.index("interrupted") + 1] == "True"  # the module is usable after the interruption