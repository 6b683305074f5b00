"""A pressure study (the paper's Table 2 and Figs 21-22): the Hopf point mu0 and the
limit cycle at 1.1 mu0 for brake pressures from 8 to 20 bar, plotted with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/pressure_study.py [out.png] [points]

A pressure where no cycle was found is left out of the amplitude plot (and said so):
raise_on_failure=False returns the study with each point's own status instead of raising.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import whirl  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "pressure_study.png"
count = int(sys.argv[2]) if len(sys.argv) > 2 else 7
pressures = np.linspace(8e5, 2e6, count)
study = whirl.study("brake-sinou2004", parameter="P", values=pressures, no_reduced=True, raise_on_failure=False)
dofs = study.points[0].hopf.dof_names
xs, phis = dofs.index("xs"), dofs.index("phis")
found = [p for p in study.points if p.cycle is not None and p.cycle.ok]
for p in study.points:
    if p.cycle is None or not p.cycle.ok:
        print(f"P = {p.value / 1e5:.1f} bar: no cycle ({p.cycle.message if p.cycle else p.hopf.message})")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
ax1.plot(study.values / 1e5, study.critical_values, "o-")
ax1.set(xlabel="pressure P (bar)", ylabel="mu0", title="Hopf point")
bar = np.array([p.value for p in found]) / 1e5
ax2.plot(bar, [p.cycle.half_peak_to_peak[xs] * 1e3 for p in found], "o-", label="xs (mm)")
ax2.plot(bar, [p.cycle.half_peak_to_peak[phis] * 1e3 for p in found], "s-", label="phis (mrad)")
ax2.set(xlabel="pressure P (bar)", ylabel="half peak-to-peak", title="limit cycle at 1.1 mu0 (full HB)")
ax2.legend()
fig.tight_layout()
fig.savefig(out, dpi=100)
print(f"{len(found)} of {len(study.points)} pressures with a cycle; figure written to {out}")
