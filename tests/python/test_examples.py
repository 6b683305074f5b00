"""The Python examples and the notebook run (headless: matplotlib's Agg backend,
`jupyter nbconvert --execute`), and what they print is checked where it has a
known answer.
"""
import json
import os
import re
import subprocess
import sys

from conftest import SOURCE

EXAMPLES = os.path.join(SOURCE, "examples", "python")


def run_example(name, *args, cwd):
    p = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *args], capture_output=True, text=True,
                       cwd=cwd, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_paper_pipeline(tmp_path):
    out = run_example("paper_pipeline.py", cwd=tmp_path)
    assert "mu0 = 0.41458415" in out  # the README's value at 10 bar
    rows = {line[:38].strip(): [float(v) for v in line[38:].split()] for line in out.splitlines()[-3:]}
    hb, integration = rows["full-system HB (H=7)"], rows["time integration (adaptive)"]
    reduced = rows["reduced chain (m=2, Pade [3/2], H=1)"]
    # Two independent routes to one cycle agree (amplitudes to 0.1 %, frequency to 1e-4);
    # the paper's chain overestimates the amplitudes this far above mu0 (README).
    assert all(abs(a / b - 1) < 1e-3 for a, b in zip(hb[:2], integration[:2]))
    assert abs(hb[2] / integration[2] - 1) < 1e-4
    assert reduced[0] > 1.5 * hb[0]


def test_pressure_study(tmp_path):
    out = run_example("pressure_study.py", str(tmp_path / "study.png"), "3", cwd=tmp_path)
    assert (tmp_path / "study.png").stat().st_size > 10000 and "figure written" in out


def test_user_model(tmp_path):
    out = run_example("user_model.py", cwd=tmp_path)  # asserts the closed form itself
    assert len(out.strip().splitlines()) == 5


def test_monte_carlo(tmp_path):
    out = run_example("monte_carlo.py", "60", cwd=tmp_path)
    m = re.search(r"propensity ([\d.]+) % \(95 % Wilson interval ([\d.]+) - ([\d.]+) %\)", out)
    assert m, out
    share, low, high = map(float, m.groups())
    assert 0 <= low <= share <= high <= 100


def test_notebook_runs_headless(tmp_path):
    notebook = os.path.join(EXAMPLES, "brake_squeal.ipynb")
    with open(notebook) as f:
        committed = json.load(f)
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in committed["cells"] if c["cell_type"] == "code"), "commit the notebook without outputs"
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the kernel's inline backend draws the figures
    p = subprocess.run(["jupyter", "nbconvert", "--to", "notebook", "--execute", "--output-dir", str(tmp_path),
                        "--ExecutePreprocessor.timeout=300", notebook], capture_output=True, text=True, timeout=600,
                       env=env)
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "brake_squeal.ipynb") as f:
        executed = json.load(f)
    outputs = [o for c in executed["cells"] if c["cell_type"] == "code" for o in c["outputs"]]
    assert not [o for o in outputs if o["output_type"] == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 3
