"""Shared fixtures of the Python module's tests (run by CTest: tests/python/CMakeLists.txt).

The environment gives the build: PYTHONPATH (build/python), WHIRL_CLI (the `whirl`
executable of the same build) and WHIRL_SOURCE_DIR.
"""
import json
import os
import subprocess

import pytest

import whirl

CLI = os.environ.get("WHIRL_CLI", "")
SOURCE = os.environ.get("WHIRL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# Keys whose values are wall-clock times: they differ between any two runs.
TIMING_KEYS = {"wall_s", "timings"}


def run_cli(*args, expect=0):
    """`whirl ARGS`: the completed process (stdout, stderr, returncode), checked against `expect`."""
    assert CLI, "WHIRL_CLI is not set (run the tests through CTest)"
    p = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    if expect is not None:
        assert p.returncode == expect, f"whirl {' '.join(args)}: exit {p.returncode}\n{p.stderr}"
    return p


def cli_json(*args, expect=0):
    """The object `whirl ARGS --json` prints."""
    return json.loads(run_cli(*args, "--json", "-q", expect=expect).stdout)


def without_timings(value):
    """`value` (a JSON document as Python objects) without the wall-clock keys."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def first_difference(a, b, path="$"):
    """Where two JSON documents differ (exact equality, key order included), or None."""
    if type(a) is not type(b):
        return f"{path}: {a!r} ({type(a).__name__}) != {b!r} ({type(b).__name__})"
    if isinstance(a, dict):
        if list(a) != list(b):
            return f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            d = first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


@pytest.fixture(scope="session")
def brake():
    return whirl.load_model("brake-sinou2004")


@pytest.fixture(scope="session")
def two_dof():
    return whirl.load_model("two-dof-mode-coupling")
