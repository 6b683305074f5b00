#!/usr/bin/python3
"""Issue 3 benchmark: wall time of whirl's time integration of the brake at 1.1 mu0
to a settled limit cycle, for each method, beside scipy's solve_ivp (DOP853) on the
same model written independently in numpy (scripts/reference/brake_reference.py),
at the same tolerance and over the same simulated time, as ratios in one run.

usage: bench/integration_vs_scipy.py [--whirl build/bin/whirl] [--rtol 1e-8]

whirl's wall_s is the integration alone (the model load and the Hopf search are
excluded, as they are from scipy's number: the reference times its solve_ivp calls).
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "..", "scripts", "reference", "brake_reference.py")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--whirl", default=os.path.join(HERE, "..", "build", "bin", "whirl"))
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--atol", type=float, default=1e-12)
    a = ap.parse_args()
    rows = []
    t_settle = None
    for method in ("adaptive", "implicit", "rk4"):
        p = subprocess.run([a.whirl, "simulate", "--mu-factor", "1.1", "--method", method, "--rtol", str(a.rtol),
                            "--atol", str(a.atol), "--json", "--quiet"], capture_output=True, text=True, check=True)
        j = json.loads(p.stdout)
        rows.append((f"whirl {method}", j["wall_s"], j["t_final_s"], j["rhs_evaluations"], j["settled"]))
        if method == "adaptive":
            t_settle = j["t_final_s"]
    p = subprocess.run(["/usr/bin/python3", REFERENCE, "simulate", "--mu-factor", "1.1", "--t-end", str(t_settle),
                        "--rtol", str(a.rtol), "--atol", str(a.atol), "--json"],
                       capture_output=True, text=True, check=True)
    s = json.loads(p.stdout)
    scipy_wall = s["wall_s"]
    print(f"brake at 1.1 mu0, rtol {a.rtol:g}, atol {a.atol:g}; scipy DOP853 run to whirl's settling time "
          f"t = {t_settle:.3f} s\n")
    print(f"{'route':<24}{'wall (s)':>10}{'t_final (s)':>13}{'rhs calls':>12}{'settled':>9}{'x faster than scipy':>21}")
    print(f"{'scipy DOP853':<24}{scipy_wall:>10.3f}{t_settle:>13.3f}{s['nfev']:>12}{'-':>9}{1.0:>21.1f}")
    for name, wall, tf, nfev, settled in rows:
        # Normalise by simulated time so that a run that settles earlier is not flattered.
        ratio = (scipy_wall / t_settle) / (wall / tf)
        print(f"{name:<24}{wall:>10.3f}{tf:>13.3f}{nfev:>12}{str(settled):>9}{ratio:>21.1f}")


if __name__ == "__main__":
    sys.exit(main())
