#!/usr/bin/env python3
"""Cost of the FE chain against model size (issue 10; docs/fe-models.md).

usage: /usr/bin/python3 bench/fe_scaling.py [--sizes 1000 10000 100000] [--whirl build/bin/whirl]
                                            [--cycle] [--out docs/fe-scaling.md] [--figure DIR/fe_scaling.png]

For each size it builds the FE brake with scripts/fe_brake.py and times whirl's commands, each
run as a separate process, wall time best of --repeat runs:
  equilibrium   whirl equilibrium           (sparse Newton, UMFPACK)
  eigen         whirl eigen                 (band 0-8000 Hz: shift-invert Arnoldi)
  hopf          whirl hopf                  (scan on a reduction, refinement on the full model)
  reduced hopf  whirl hopf --modes 40 --static-modes   (reduction + the dense chain's Hopf point)
  cycle         whirl limit-cycle --modes 40 --static-modes -H 5   (with --cycle)
The machines are noisy, so the table gives each stage also as a ratio to the equilibrium of the
same size (same process tree, same minute) and the exponent of the growth between sizes.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def timed(cmd, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        best = min(best, time.perf_counter() - t)
        out = p
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--whirl", default=os.path.join(ROOT, "build", "bin", "whirl"))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--cycle", action="store_true", help="also time the limit cycle of the reduction")
    ap.add_argument("--out", help="markdown table (default: stdout)")
    ap.add_argument("--figure", help="log-log PNG of the stages' wall times")
    a = ap.parse_args()
    band = ["--band-max-hz", "8000", "--json", "-q"]
    stages = {"equilibrium": ["equilibrium", "--json", "-q"], "eigen": ["eigen", *band], "hopf": ["hopf", *band],
              "reduced hopf": ["hopf", "--modes", "40", "--static-modes", *band]}
    if a.cycle:
        stages["cycle"] = ["limit-cycle", "--modes", "40", "--static-modes", "-H", "5", "--max-points", "400",
                           "--mu-factor", "1.05", "--json", "-q"]
    rows = []
    with tempfile.TemporaryDirectory() as root:
        for n in a.sizes:
            folder = f"{root}/n{n}"
            t0 = time.perf_counter()
            info = subprocess.run([sys.executable, f"{ROOT}/scripts/fe_brake.py", "--dofs", str(n), "--out", folder],
                                  check=True, capture_output=True, text=True)
            row = {"target": n, "dofs": json.loads(info.stdout.strip().splitlines()[-1])["dofs"],
                   "generate": time.perf_counter() - t0}
            for name, args in stages.items():
                wall, p = timed([a.whirl, *args, "-m", f"{folder}/model.toml"], a.repeat)
                row[name] = wall if p.returncode == 0 else None
                row[name + " status"] = p.returncode
                print(f"n={row['dofs']} {name}: {wall:.2f} s (exit {p.returncode})", file=sys.stderr)
            rows.append(row)
    names = ["generate", *stages]
    lines = ["| DOFs | " + " | ".join(f"{s} (s)" for s in names) + " | " +
             " | ".join(f"{s} / equilibrium" for s in stages if s != "equilibrium") + " |",
             "|" + "---|" * (1 + len(names) + len(stages) - 1)]
    for r in rows:
        cells = [f"{r[s]:.2f}" if r[s] is not None else f"failed ({r[s + ' status']})" if s in stages else "" for s in names]
        ratios = [f"{r[s] / r['equilibrium']:.1f}" if r[s] and r["equilibrium"] else "" for s in stages if s != "equilibrium"]
        lines.append(f"| {r['dofs']} | " + " | ".join(cells) + " | " + " | ".join(ratios) + " |")
    if len(rows) > 1:
        lines += ["", "Growth exponent d log(time) / d log(DOFs) between consecutive sizes:", ""]
        for r0, r1 in zip(rows, rows[1:]):
            k = math.log(r1["dofs"] / r0["dofs"])
            exps = [f"{s} {math.log(r1[s] / r0[s]) / k:.2f}" for s in names if r0.get(s) and r1.get(s)]
            lines.append(f"- {r0['dofs']} to {r1['dofs']}: " + ", ".join(exps))
    text = "\n".join(lines) + "\n"
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    else:
        print(text)
    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for s in names:
            pts = [(r["dofs"], r[s]) for r in rows if r.get(s)]
            if pts:
                ax.loglog(*zip(*pts), "o-", label=s)
        x = [r["dofs"] for r in rows]
        ax.loglog(x, [rows[0]["equilibrium"] * (v / x[0]) ** 1.5 for v in x], "k:", label="n^1.5")
        ax.set_xlabel("DOFs")
        ax.set_ylabel("wall time (s)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.figure, dpi=120)


if __name__ == "__main__":
    main()
