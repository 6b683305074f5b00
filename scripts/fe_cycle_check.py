#!/usr/bin/env python3
"""The reduced model's limit cycle against the full FE model's time integration
(docs/fe-models.md "The reduced cycle against the full model").

usage: /usr/bin/python3 scripts/fe_cycle_check.py [--whirl build/bin/whirl] [--dofs 1000]
           [--factor 1.05] [--modes 40 80 160] [-H 5] [--band-max-hz 20000] [--out docs/fe-cycle-check.md]

The brake is `scripts/fe_brake.py --variant cycle-check` (its first crossing over all
frequencies is isolated and supercritical on the smallest mesh; the default design's is not,
see fe_brake.py), built into a temporary folder. At mu = factor x mu0 (mu0
the full model's Hopf point, `whirl hopf`):
  * the full model: `whirl simulate` (IDA BDF with KLU on every DOF) from the equilibrium
    plus a small multiple of the unstable mode, run until the per-period amplitude settles;
  * each reduction (N normal modes, the static shape and the contact pairs' static residual
    modes): `whirl limit-cycle --modes N --static-modes` (harmonic balance on the reduction)
    at the same mu, its cycle mapped to the full DOFs.
Compared: the half peak-to-peak amplitude of every DOF the integration recorded (the contact
pairs' DOFs and the largest of the unstable mode) and the frequency. Also listed: every
unstable eigenvalue at that mu up to --wide-hz (the integration sees all of them).
Every number is whirl's JSON output; exit 1 when the check's 1 % is missed.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def whirl(exe, *args, ok=(0,)):
    t = time.perf_counter()
    p = subprocess.run([exe, *args, "--json", "-q"], capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode not in ok:
        sys.exit(f"whirl {' '.join(args)}: exit {p.returncode}\n{p.stderr.strip()[-2000:]}")
    return json.loads(p.stdout), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--whirl", default=os.path.join(HERE, "..", "build", "bin", "whirl"))
    ap.add_argument("--dofs", type=float, default=1000, help="target size of the generated brake")
    ap.add_argument("--factor", type=float, default=1.05, help="mu = factor x mu0 of the full model")
    ap.add_argument("--modes", type=int, nargs="+", default=[40, 80, 160], help="normal modes of the reductions")
    ap.add_argument("-H", "--harmonics", type=int, default=5, help="harmonics of the reductions' harmonic balance")
    ap.add_argument("--band-max-hz", default="20000", help="band of the Hopf searches and the integration's start")
    ap.add_argument("--band-shifts", default="6", help="shifts across the band")
    ap.add_argument("--t-end", default="0.1", help="end of the full model's integration (s); it stops once settled")
    ap.add_argument("--wide-hz", default="40000", help="band in which the unstable eigenvalues at mu are listed")
    ap.add_argument("--tolerance", type=float, default=0.01, help="relative amplitude error the check allows")
    ap.add_argument("--out", help="markdown report (default: stdout only)")
    a = ap.parse_args()
    band = ["--band-max-hz", a.band_max_hz, "--band-shifts", a.band_shifts]
    with tempfile.TemporaryDirectory() as d:
        gen = subprocess.run([sys.executable, f"{HERE}/fe_brake.py", "--dofs", str(a.dofs), "--out", d,
                              "--variant", "cycle-check"],
                             check=True, capture_output=True, text=True)
        dofs = json.loads(gen.stdout.strip().splitlines()[-1])["dofs"]
        model = ["-m", f"{d}/model.toml"]
        h, _ = whirl(a.whirl, "hopf", *model, *band)
        mu0, mu = h["critical_value"], a.factor * h["critical_value"]
        at = ["--set", f"mu={mu!r}"]
        wide, _ = whirl(a.whirl, "eigen", *model, *at, "--band-max-hz", a.wide_hz, "--band-shifts", "8")
        unstable = [(m["frequency_hz"], m["real_part"]) for m in wide["modes"] if m["real_part"] > 0]
        sim, sim_wall = whirl(a.whirl, "simulate", *model, *at, *band, "--t-end", a.t_end, ok=(0, 3, 4, 5))
        rows = []
        for n in a.modes:
            red = ["--modes", str(n), "--static-modes", *band]
            hr, _ = whirl(a.whirl, "hopf", *model, *red)
            lc, wall = whirl(a.whirl, "limit-cycle", *model, *red, "--mu-factor", repr(mu / hr["critical_value"]),
                             "-H", str(a.harmonics), "-o", f"{d}/cycle.csv", ok=(0, 3, 4, 5))
            lc["amplitudes"] = period_amplitudes(f"{d}/cycle.csv") if lc["status"] == "converged" else None
            rows.append((n, hr, lc, wall))
    lines = report(a, dofs, mu0, h, mu, unstable, sim, sim_wall, rows)
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    best = [e for e in (amplitude_error(sim, lc) for *_, lc, _ in rows[-1:]) if e is not None]
    sys.exit(0 if best and best[0][0] <= a.tolerance else 1)


def period_amplitudes(path):
    """{DOF: half peak-to-peak} of the period in a `limit-cycle --out` CSV (every full DOF)."""
    with open(path) as f:
        names = f.readline().strip().split(",")[1:]
    x = np.loadtxt(path, delimiter=",", skiprows=1)[:, 1:]
    return dict(zip(names, 0.5 * (x.max(axis=0) - x.min(axis=0))))


def amplitude_error(sim, lc):
    """(worst error over the DOFs the integration recorded, relative to the largest amplitude;
    relative error of the largest DOF's amplitude; that DOF) of the reduced cycle against the
    integration, None without both."""
    if sim.get("half_peak_to_peak") is None or not lc.get("amplitudes"):
        return None
    full, red = sim["half_peak_to_peak"], lc["amplitudes"]
    top = max(full, key=lambda k: full[k])
    worst = max(abs(red[k] - full[k]) for k in full) / full[top]
    return worst, (red[top] - full[top]) / full[top], top


def report(a, dofs, mu0, h, mu, unstable, sim, sim_wall, rows):
    cmd = f"/usr/bin/python3 scripts/fe_cycle_check.py --dofs {a.dofs:g} --factor {a.factor} " \
          f"--modes {' '.join(map(str, a.modes))} -H {a.harmonics} --band-max-hz {a.band_max_hz} " \
          f"--band-shifts {a.band_shifts}"
    out = ["# FE brake: the reduced cycle against the full model's time integration", "",
           f"Generated by `{cmd}`; every number is whirl's JSON output. Wall times are on the machine that "
           "ran the script (2 shared cores).", "",
           f"Brake of `scripts/fe_brake.py --dofs {a.dofs:g} --variant cycle-check`: {dofs} DOFs. Full model's Hopf point "
           f"(`whirl hopf`, band 0-{a.band_max_hz} Hz): mu0 = {mu0:.8f} at {h['frequency_hz']:.2f} Hz. "
           f"The check is at mu = {a.factor} mu0 = {mu:.8f}.", "",
           f"Unstable eigenvalues there up to {a.wide_hz} Hz (`whirl eigen`): " +
           (", ".join(f"{f:.1f} Hz (Re {r:.3g} 1/s)" for f, r in unstable) or "none") + ".", ""]
    if sim.get("half_peak_to_peak") is None:
        out += [f"The full model's integration (`whirl simulate`) did not give a cycle: {sim['status']}, "
                f"{sim['message']} (t = {sim['t_final_s']:.4g} s, {sim['steps']} steps, {sim_wall:.0f} s).", ""]
        return out
    full = sim["half_peak_to_peak"]
    top = max(full, key=lambda k: full[k])
    out += [f"Full model (`whirl simulate --t-end {a.t_end}`, IDA BDF + KLU, rtol 1e-8): {sim['status']}, "
            f"settled = {sim['settled']}, "
            f"t = {sim['t_final_s']:.4g} s, {sim['steps']} steps, {sim_wall:.0f} s; {len(full)} DOFs recorded; "
            f"frequency {sim['frequency_hz']:.3f} Hz; largest half peak-to-peak {full[top]:.4e} m at DOF {top}; "
            f"least contact stress {sim['contact']['min_stress_pa']:.4g} Pa "
            f"(static {sim['contact']['static_stress_pa']:.4g} Pa).", "",
            f"Reductions (`whirl limit-cycle --modes N --static-modes -H {a.harmonics}`, harmonic balance on the "
            "reduction, at the same mu; its Hopf point for reference):", "",
            "| modes | coordinates | reduced mu0 | error of mu0 | cycle status | frequency (Hz) | error of f "
            f"| amplitude at {top}: error | worst DOF error / largest amplitude | wall (s) |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for n, hr, lc, wall in rows:
        e = amplitude_error(sim, lc)
        mu0r = hr["critical_value"]
        cells = [str(n), str(lc.get("reduction", {}).get("coordinates", "")), f"{mu0r:.6f}",
                 f"{(mu0r - mu0) / mu0:.2e}", lc["status"]]
        if e is None:
            cells += ["", "", "", ""]
        else:
            fr = lc["frequency_hz"]
            cells += [f"{fr:.3f}", f"{(fr - sim['frequency_hz']) / sim['frequency_hz']:.1e}", f"{e[1]:+.2e}",
                      f"{e[0]:.2e}"]
        out.append("| " + " | ".join(cells + [f"{wall:.1f}"]) + " |")
    e = amplitude_error(sim, rows[-1][2])
    verdict = "not met: no cycle" if e is None else ("met" if e[0] <= a.tolerance else "not met") + \
        f" ({e[0]:.2g} of the largest amplitude, the worst recorded DOF)"
    out += ["", f"The check asks for {100 * a.tolerance:g} % at the smallest size with the largest reduction: "
            f"{verdict}."]
    return out


if __name__ == "__main__":
    main()
