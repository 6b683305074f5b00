#!/usr/bin/python3
"""Check a `whirl report` directory against the individual `whirl` commands.

Usage: check_report.py WHIRL_BINARY REPORT_DIR GROUP

GROUP:
  files   every figure (>= 14 PNGs, valid, non-trivial) and data file is written,
          index.html shows every figure and the run's Hopf numbers;
  linear  Table 2, the Hopf point, the sweep (Figs 3-5) and every map (Figs 6-10)
          equal the JSON of `whirl hopf/sweep/map`;
  cycles  the cycles of Figs 11-20 equal `whirl limit-cycle` / `whirl simulate`
          (JSON amplitudes and --out CSV files);
  study   Figs 21-22 and Table 2 equal `whirl study --json`.

The commands are those summary.json records next to each data file, so the
check is that the report's files hold what the commands compute, not numbers
copied from an earlier run. Exit status 0 when every check passes.
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile

WHIRL, DIR, GROUP = sys.argv[1], sys.argv[2], sys.argv[3]
S = json.load(open(os.path.join(DIR, "summary.json")))
FAILURES = []
CHECKS = [0]

# The report and the commands run the same deterministic computations; they may
# differ only by the commands' CSV output (12 significant digits, apps/cli.hpp) and and, for the maps (threaded, warm
# started from neighbouring grid points), by the equilibrium solver's tolerance.
REL_EXACT = 1e-9
REL_MAP = 1e-6
MIN_FIGURES = 14
MIN_PNG_BYTES = 15_000  # a labelled matplotlib figure with data; an empty axes is ~8 kB


def check(ok, what):
    CHECKS[0] += 1
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what)


def close(a, b, rel, scale=None):
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    s = scale if scale is not None else max(abs(a), abs(b))
    return abs(a - b) <= rel * s + 1e-300


def run(command, out_csv=None):
    args = [WHIRL] + list(command) + ["--quiet"]
    if out_csv:
        args += ["--out", out_csv]
    p = subprocess.run(args, capture_output=True, text=True)
    try:
        # A command whose computation did not converge exits non-zero but still prints
        # its JSON (e.g. a study with a subcritical point): compare it all the same.
        return json.loads(p.stdout)
    except json.JSONDecodeError:
        FAILURES.append(f"`{' '.join(args)}` exited {p.returncode} without JSON: {p.stderr.strip()[:300]}")
        return None


def read_csv(name):
    with open(name if os.path.isabs(name) else os.path.join(DIR, name)) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def fnum(x):
    try:
        return float(x)
    except ValueError:
        return x


# ------------------------------------------------------------------------- files

def check_files():
    pngs = sorted(f for f in os.listdir(DIR) if f.endswith(".png"))
    check(len(pngs) >= MIN_FIGURES, f"{len(pngs)} PNG figures, expected >= {MIN_FIGURES}")
    for p in pngs:
        data = open(os.path.join(DIR, p), "rb").read()
        check(data[:8] == b"\x89PNG\r\n\x1a\n", f"{p} is not a PNG")
        check(len(data) >= MIN_PNG_BYTES, f"{p} has only {len(data)} bytes")
    page = open(os.path.join(DIR, "index.html")).read()
    for p in pngs:
        check(f'src="{p}"' in page, f"index.html does not show {p}")
    for f in S["data_files"]:
        header, rows = read_csv(f)
        check(len(header) >= 2 and len(rows) >= 1, f"{f} has no data rows")
        check(all(len(r) == len(header) for r in rows), f"{f} has ragged rows")
    for s in S["stages"]:
        check(s["status"] == "converged", f"stage {s['name']}: {s['status']} {s['message']}")
    # The page's headline numbers are this run's (formatted as the page formats them).
    h = S["hopf"]
    check(f"{h['critical_value']:.6g}" in page, "index.html does not show the run's mu0")
    check(f"{h['frequency_hz']:.5g}" in page, "index.html does not show the run's Hopf frequency")
    for p in S.get("study", {}).get("points", []):
        check(f"{p['critical_value']:.5g}" in page, f"index.html does not show mu0 at P = {p['P_Pa']}")


# ------------------------------------------------------------------------- linear

def check_linear():
    h = S["hopf"]
    j = run(h["command"])
    if j:
        check(close(j["critical_value"], h["critical_value"], REL_EXACT), "hopf critical_value")
        check(close(j["frequency_hz"], h["frequency_hz"], REL_EXACT), "hopf frequency_hz")
    # Table 2 against `whirl hopf --set P=...`.
    header, rows = read_csv("table2.csv")
    points = {p["P_Pa"]: p for p in S["study"]["points"]}
    for r in rows:
        P, mu0, f0 = float(r[0]), float(r[2]), float(r[3])
        j = run(points[P]["command"])
        if j:
            check(close(j["critical_value"], mu0, REL_EXACT), f"table2 mu0 at P = {P}: {mu0} vs {j['critical_value']}")
            check(close(j["frequency_hz"], f0, REL_EXACT), f"table2 f0 at P = {P}")
    # Sweep (Figs 3-5): every (value, branch) row against the JSON branches.
    sw = S["sweep"]
    j = run(sw["command"])
    if j:
        header, rows = read_csv(sw["file"])
        nb = len(j["branches"])
        check(len(rows) == nb * len(j["values"]), "sweep CSV row count")
        scale = max(abs(x) for b in j["branches"] for x in b["real_part"])
        for r in rows:
            x = float(r[0])
            k = min(range(len(j["values"])), key=lambda i: abs(j["values"][i] - x))
            b = int(r[1]) - 1
            check(close(float(r[3]), j["branches"][b]["real_part"][k], REL_EXACT, scale), f"sweep real part {r[:2]}")
            check(close(float(r[5]), j["branches"][b]["frequency_hz"][k], REL_EXACT), f"sweep frequency {r[:2]}")
    # Maps (Figs 6-10): the grid of the largest real part.
    for m in S["maps"]:
        j = run(m["command"])
        if not j:
            continue
        header, rows = read_csv(m["file"])
        grid = [float(r[2]) for r in rows]
        ref = [x for row in j["max_real_part"] for x in row]
        check(len(grid) == len(ref), f"{m['figure']} grid size")
        scale = max(abs(x) for x in ref)
        for a, b in zip(grid, ref):
            check(close(a, b, REL_MAP, scale), f"{m['figure']} max real part {a} vs {b}")
        bh, brows = read_csv(m["boundary_file"])
        check(len(brows) == sum(len(c) for c in j["boundary"]), f"{m['figure']} boundary points")


# ------------------------------------------------------------------------- cycles

def check_cycles():
    with tempfile.TemporaryDirectory(prefix="whirl_check_") as tmp:
        check_cycles_in(tmp)


def check_cycles_in(tmp):
    """Re-runs each cycle's and the simulation's command, writing into the folder tmp."""
    header, rows = read_csv(S["amplitudes_file"])
    amp = {r[0]: dict(zip(header, map(fnum, r))) for r in rows}
    for name, c in S["cycles"].items():
        out = os.path.join(tmp, name + ".csv")
        j = run(c["command"], out)
        if not j:
            continue
        check(j["status"] == c["status"], f"{name}: status {j['status']} vs the report's {c['status']}")
        if c["status"] != "converged":
            continue
        check(close(j["frequency_hz"], c["frequency_hz"], REL_EXACT), f"{name} frequency")
        for dof, v in j["half_peak_to_peak"].items():
            check(close(v, c["half_peak_to_peak"][dof], REL_EXACT), f"{name} amplitude of {dof} (summary)")
            if name in ("hb", "reduced_poly", "reduced_pade"):
                check(close(v, amp[dof][name], REL_EXACT), f"{name} amplitude of {dof} (amplitudes CSV)")
        # The period written for the phase portraits equals the command's --out file.
        h1, r1 = read_csv(c["file"])
        h2, r2 = read_csv(out)
        check(len(r1) == len(r2), f"{name}: {len(r1)} samples vs {len(r2)}")
        for a, b in zip(r1, r2):
            for k in range(len(h2)):  # t_s then the displacements (the report adds velocities)
                check(close(float(a[k]), float(b[k]), REL_EXACT, max(1e-30, abs(float(b[k])))), f"{name} cycle {h2[k]}")
    sim = S["simulation"]
    out = os.path.join(tmp, "sim.csv")
    dofs = [h.rsplit("_", 1)[0] for h in read_csv(sim["time_history_file"])[0][1:]]
    j = run(sim["command"] + ["--dofs", ",".join(dofs)], out)
    if j:
        check(close(j["frequency_hz"], sim["frequency_hz"], REL_EXACT), "simulation frequency")
        for dof, v in j["half_peak_to_peak"].items():
            check(close(v, amp[dof]["integration"], REL_EXACT), f"simulation amplitude of {dof}")
        h1, r1 = read_csv(sim["time_history_file"])
        h2, r2 = read_csv(out)
        check(len(r1) == len(r2), "time history length")
        scale = max(abs(float(x)) for r in r2 for x in r[1:])
        for a, b in zip(r1, r2):
            check(close(float(a[0]), float(b[0]), REL_EXACT), f"time history: t = {a[0]} vs {b[0]}")
            check(all(close(float(x), float(y), REL_EXACT, scale) for x, y in zip(a[1:], b[1:])),
                  f"time history at t = {b[0]}")


# ------------------------------------------------------------------------- study

def check_study():
    st = S["study"]
    j = run(st["command"])
    if not j:
        return
    check(j["status"] == st["status"], f"study status {j['status']} vs the report's {st['status']}")
    header, rows = read_csv(st["amplitudes_file"])
    amp = {(float(r[0]), r[1]): dict(zip(header, map(fnum, r))) for r in rows}
    t_header, t_rows = read_csv(st["table2_file"])
    table2 = {float(r[0]): float(r[2]) for r in t_rows}
    dofs = [d for d in S["dofs"]]
    for p in j["points"]:
        P = p["value"]
        check(close(p["critical_value"], table2[P], REL_EXACT), f"study mu0 at P = {P} vs table2.csv")
        for key, method in (("cycle", "hb"), ("reduced", "reduced_pade")):
            c = p[key]
            report_status = next(q for q in st["points"] if q["P_Pa"] == P)[method]["status"]
            check(c["status"] == report_status, f"study {method} status at P = {P}")
            if c["status"] != "converged":
                check((P, method) not in amp, f"study {method} at P = {P}: amplitudes of a failed cycle written")
                continue
            for d in dofs:
                col = next(h for h in header if h.startswith(d["name"] + "_"))
                check(close(c["half_peak_to_peak"][d["name"]], amp[(P, method)][col], REL_EXACT),
                      f"study {method} amplitude of {d['name']} at P = {P}")


{"files": check_files, "linear": check_linear, "cycles": check_cycles, "study": check_study}[GROUP]()
print(f"check_report.py {GROUP}: {CHECKS[0]} checks, {len(FAILURES)} failures")
sys.exit(1 if FAILURES else 0)
