"""Each function of the module against the CLI on the bundled brake: to_dict() is
exactly the object `whirl COMMAND --json` prints (every key, in order, every number
to the last digit; only wall-clock times differ between two runs), with the same
keywords spelt as the CLI's options, and the same defaults as `whirl COMMAND --help`.
"""
import re

import pytest

import whirl
from conftest import cli_json, first_difference, run_cli, without_timings

# (function, Python keywords, --set overrides). The CLI arguments are derived from
# the keywords by the naming rule of the module: --name-with-dashes, `from_` is
# --from, True flags are given bare, sequences comma-separated.
CASES = [
    ("equilibrium", {}, {}),
    ("eigen", {}, {"mu": 0.45}),
    ("sweep", {"steps": 11, "to": 0.6}, {}),
    ("hopf", {}, {}),
    ("hopf", {"from_": 0.3, "to": 0.5, "scan_steps": 8}, {"P": 1.5e6}),
    ("hopf", {"parameter": "P", "from_": 5e5}, {"mu": 0.42}),
    ("hopf_curve", {"steps": 5}, {}),
    ("map", {"x_steps": 9, "y_steps": 7}, {}),
    ("simulate", {"mu_factor": 1.1}, {}),
    ("limit_cycle", {}, {}),
    ("limit_cycle", {"method": "reduced", "pade": "none", "order": 3}, {}),
    ("branch", {"to_factor": 1.02, "harmonics": 3, "no_checks": True}, {}),
    ("study", {"values": [1e6, 2e6], "no_reduced": True}, {}),
]


def cli_args(kwargs):
    args = []
    for name, value in kwargs.items():
        option = "--" + name.rstrip("_").replace("_", "-")
        if value is True:
            args.append(option)
        elif isinstance(value, (list, tuple)):
            args += [option, ",".join(v if isinstance(v, str) else repr(float(v)) for v in value)]
        else:
            args += [option, str(value)]
    return args


def set_args(sets):
    out = []
    for name, value in sets.items():
        out += ["--set", f"{name}={value!r}"]
    return out


def cli_command(function):
    return function.replace("_", "-")


@pytest.mark.parametrize("function,kwargs,sets", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_to_dict_is_the_cli_json(brake, function, kwargs, sets):
    expected = cli_json(cli_command(function), *cli_args(kwargs), *set_args(sets), expect=None)
    result = getattr(whirl, function)(brake.with_parameters(**sets), raise_on_failure=False, **kwargs)
    got = result.to_dict()
    assert got["status"] == result.status
    difference = first_difference(without_timings(got), without_timings(expected))
    assert difference is None, difference


def test_two_dof_model_by_name():
    expected = cli_json("hopf", "--model", "two-dof-mode-coupling")
    got = whirl.hopf("two-dof-mode-coupling").to_dict()
    assert first_difference(got, expected) is None


def test_report(tmp_path):
    # The same directory for both runs: it is part of the object.
    out = str(tmp_path / "report")
    kwargs = {"fast": True, "no_plot": True, "no_branch": True}
    expected = cli_json("report", "--out", out, *cli_args(kwargs), expect=None)
    got = whirl.report(out=out, raise_on_failure=False, **kwargs).to_dict()
    difference = first_difference(without_timings(got), without_timings(expected))
    assert difference is None, difference


# Options that only shape the CLI's own output (the results hold the arrays), that
# the Model argument stands for, or that act on the CLI's process (--time-limit; in
# Python a progress callback that raises, or Ctrl-C, stops a run); every other
# option is a keyword.
OUTPUT_ONLY = {"help", "model", "set", "json", "quiet", "out", "boundary_out", "dofs", "modes", "time_limit"}
# CLI11's `  -p,--parameter TEXT=mu      help` -> ("parameter", "mu")
HELP_DEFAULT = re.compile(r"^\s+(?:-\w+,)?--([\w-]+)\s+[A-Z]+=(\S+)")


def cli_options(command):
    """Every --option of `whirl COMMAND --help`, dashes to underscores."""
    found = re.findall(r"^\s+(?:-\w+,)?--([\w-]+)", run_cli(command, "--help").stdout, re.M)
    return {name.replace("-", "_") for name in found}


@pytest.mark.parametrize("function", whirl.COMMANDS)
def test_every_cli_option_is_a_keyword(function):
    import inspect

    python = set(inspect.signature(getattr(whirl, function)).parameters)
    options = {"from_" if o == "from" else o for o in cli_options(cli_command(function))}
    missing = options - OUTPUT_ONLY - python
    assert not missing, f"options of `whirl {cli_command(function)}` without a keyword in whirl.{function}: {missing}"
    if function == "report":
        assert "out" in python  # the report's --out is its directory, not a CSV file


def cli_defaults(command):
    out = {}
    for line in run_cli(command, "--help").stdout.splitlines():
        m = HELP_DEFAULT.match(line)
        if m:
            out[m.group(1).replace("-", "_")] = m.group(2)
    return out


def same_default(text, value):
    if isinstance(value, bool):
        return text.lower() in ("true", "1") if value else text.lower() in ("false", "0")
    if isinstance(value, (int, float)):
        return float(text) == float(value)
    if isinstance(value, list):
        items = [t for t in re.split(r"[\[\],\s]+", text) if t]
        return len(items) == len(value) and all(float(t) == float(v) for t, v in zip(items, value))
    return text == str(value)


@pytest.mark.parametrize("function", whirl.COMMANDS)
def test_defaults_are_the_cli_defaults(function):
    import inspect

    cli = cli_defaults(cli_command(function))
    python = {name: p.default for name, p in inspect.signature(getattr(whirl, function)).parameters.items()}
    assert python["model"] == cli.pop("model") == "brake-sinou2004"
    for name, text in cli.items():
        key = "from_" if name == "from" else name
        assert key in python, f"--{name} of `whirl {cli_command(function)}` has no keyword in whirl.{function}"
        assert same_default(text, python[key]), f"{function}: --{name}={text} but {key}={python[key]!r}"
    # Every command with options shows some defaults: the parsing above found them.
    assert len(cli) >= min(2, len(python) - 2), (function, cli)
