#!/usr/bin/python3
"""Draw the figures and index.html of `whirl report` from the data it wrote.

Usage: /usr/bin/python3 make_report.py DIR [--quiet]   (the closing line goes to stderr; --quiet drops it)

DIR holds summary.json and one CSV per figure, written by whirl::write_report
(src/study/report.cpp). This script does no numerics: it plots the CSV columns
and formats the numbers of summary.json. Every number on the page comes from
those files; the paper's published values come from summary.json's "paper" block
and are always labelled as the paper's. Needs matplotlib (Debian: python3-matplotlib).
"""

import csv
import html
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:  # pragma: no cover - reported to the user in one line
    sys.exit(f"make_report.py: {e}; install matplotlib (Debian: apt-get install python3-matplotlib)")

ARGS = [a for a in sys.argv[1:] if a not in ("-q", "--quiet")]
QUIET = len(ARGS) < len(sys.argv) - 1  # -q / --quiet: no closing line
DIR = ARGS[0] if ARGS else "."
S = json.load(open(os.path.join(DIR, "summary.json")))

# Line conventions of the paper: the original (full) system solid, the reduced methods dashed.
FULL = dict(color="black", lw=1.4, ls="-")
HB = dict(color="tab:blue", lw=2.6, ls="-", alpha=0.45)
REDUCED_POLY = dict(color="tab:red", lw=1.5, ls="--")
REDUCED_PADE = dict(color="tab:red", lw=1.5, ls="--")
PRESSURE_COLOURS = ["tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown"]

plt.rcParams.update({"figure.dpi": 110, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
                     "savefig.bbox": "tight"})

FIGURES = []  # (png, paper figure, caption, paper line, whirl line)
UNIT_LABEL = {"m": "m", "rad": "rad", "-": "-", "Pa": "Pa"}
GREEK = {"mu": "μ", "alpha": "α", "ths": "θs", "thr": "θr", "pss": "ψs", "psr": "ψr", "phis": "φs",
         "tha": "θa", "thb": "θb", "psa": "ψa", "psb": "ψb", "xs": "Xs", "xr": "Xr",
         "ya": "ya", "yb": "yb", "za": "za", "zb": "zb", "K2": "K2", "P": "P"}


# ----------------------------------------------------------------------------- helpers

def path(name):
    return os.path.join(DIR, name)


def read_csv(name):
    """Columns of a CSV file as numpy arrays (float where every entry parses, else str)."""
    with open(path(name)) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out = {}
    for i, h in enumerate(header):
        col = [r[i] for r in body]
        try:
            out[h] = np.array([float(v) for v in col])
        except ValueError:
            out[h] = np.array(col)
    return out


def g(x, digits=4):
    """A number as the page shows it."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if x == 0:
        return "0"
    if not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}g}"


def pct(x, digits=3):
    return "—" if x is None else f"{100 * x:+.{digits}g} %"


def dof_unit(name):
    for d in S["dofs"]:
        if d["name"] == name:
            return d["unit"]
    return "-"


def col(name, unit):
    u = "".join("_" if ch in "/ *." else ("" if ch == "^" else ch) for ch in unit)
    if unit == "-":
        u = "1"
    return f"{name}_{u or '1'}"


def dof_col(name):
    return col(name, dof_unit(name))


def vel_col(name):
    u = dof_unit(name)
    return col(name + "_dot", "1/s" if u == "-" else u + "/s")


def pname(name):
    return GREEK.get(name, name)


def param_label(name, unit):
    return f"{pname(name)} ({unit})" if unit and unit != "-" else f"{pname(name)} (-)"


def axis_scale(p):
    """Pressures are shown in bar, as in the paper; everything else in its SI unit."""
    return 1e5 if p["name"] == "P" and p["unit"] == "Pa" else 1.0


def axis_unit(p):
    return "bar" if axis_scale(p) != 1.0 else ("" if p["unit"] == "-" else p["unit"])


def axis_label(p):
    return f"{pname(p['name'])} ({axis_unit(p) or '-'})"


def dofs_present(names):
    have = {d["name"] for d in S["dofs"]}
    return [n for n in names if n in have]


def stage(name):
    for s in S.get("stages", []):
        if s["name"] == name:
            return s
    return None


def placeholder(png, title, why):
    fig, ax = plt.subplots(figsize=(6, 3))
    ax.axis("off")
    ax.text(0.5, 0.5, f"{title}\n\nnot computed in this run:\n{why}", ha="center", va="center", wrap=True)
    fig.savefig(path(png))
    plt.close(fig)


def add(png, paper, caption, paper_line, whirl_line, data):
    FIGURES.append(dict(png=png, paper=paper, caption=caption, paper_line=paper_line, whirl_line=whirl_line,
                        data=data))


def get(d, *keys, default=None):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d


MU = S["parameter"]
MU_L = pname(MU)
FACTOR = S["factor"]
HOPF = S.get("hopf", {})
MU0 = HOPF.get("critical_value")
F0 = HOPF.get("frequency_hz")
PAPER = S["paper"]


# ----------------------------------------------------------------------------- Figs 3-5

def eigen_figures():
    sw = S.get("sweep", {})
    pngs = ["fig03_frequencies.png", "fig04_real_parts.png", "fig05_complex_plane.png"]
    caps = ["Fig. 3. Coupling of two eigenvalues.", "Fig. 4. Evolution of the real part of eigenvalues.",
            "Fig. 5. Evolution of the eigenvalues in the complex plane."]
    if sw.get("status") != "converged":
        for p, c in zip(pngs, caps):
            placeholder(p, c, sw.get("message", "sweep failed"))
            add(p, c.split(".")[0] + "." + c.split(".")[1], c, "", "sweep failed: " + sw.get("message", ""), [])
        return
    d = read_csv(sw["file"])
    xcol = next(iter(d))
    mu, br, role = d[xcol], d["branch"], d["role"]
    re, f = d["real_part_1_s"], d["frequency_hz"]
    crit, partner = sw["critical_branch"], sw["partner_branch"]
    pair_re = re[(br == crit) | (br == partner)]
    styles = {crit: dict(color="tab:red", lw=2.0,
                         label=f"critical mode ({'+'.join(sw['critical_dofs'])}, "
                               f"{g(sw['critical_frequency_first_hz'])} Hz at {MU_L} = {g(sw['from'])})"),
              partner: dict(color="tab:blue", lw=2.0,
                            label=f"partner ({'+'.join(sw['partner_dofs'])}, "
                                  f"{g(sw['partner_frequency_first_hz'])} Hz at {MU_L} = {g(sw['from'])})")}

    def each_branch(ax, xf, yf):
        for b in np.unique(br):
            m = br == b
            st = styles.get(int(b), dict(color="0.7", lw=0.7))
            ax.plot(xf(m), yf(m), **st)

    def mark_mu0(ax):
        if MU0:
            ax.axvline(MU0, color="k", ls=":", lw=1)
            ax.annotate(f"{MU_L}0 = {g(MU0)}", (MU0, 0.02), xycoords=("data", "axes fraction"), rotation=90,
                        ha="right", va="bottom", fontsize=8)

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    each_branch(ax, lambda m: mu[m], lambda m: f[m])
    fsel = f[(br == crit) | (br == partner)]
    pad = 0.6 * (fsel.max() - fsel.min()) + 0.002 * fsel.max()
    ax.set_ylim(fsel.min() - pad, fsel.max() + pad)  # the window of the coalescing pair (other modes grey)
    ax.set_xlabel(f"friction coefficient {MU_L} (-)")
    ax.set_ylabel("frequency Im(λ)/2π (Hz)")
    mark_mu0(ax)
    ax.set_title("Fig. 3: coupling of two eigenvalues (frequencies)")
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path(pngs[0]))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    each_branch(ax, lambda m: mu[m], lambda m: re[m])
    lo, hi = pair_re.min(), pair_re.max()
    ax.set_ylim(lo - 0.15 * (hi - lo), hi + 0.15 * (hi - lo))
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel(f"friction coefficient {MU_L} (-)")
    ax.set_ylabel("real part Re(λ) (1/s)")
    mark_mu0(ax)
    ax.set_title("Fig. 4: real parts of the eigenvalues")
    ax.legend(loc="lower left", fontsize=8)
    fig.savefig(path(pngs[1]))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for b in (crit, partner):
        m = br == b
        ax.plot(re[m], f[m], **styles[b])
        ax.plot(re[m][0], f[m][0], "o", color=styles[b]["color"], ms=5)
        ax.plot(re[m][-1], f[m][-1], "s", color=styles[b]["color"], ms=5)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("real part Re(λ) (1/s)")
    ax.set_ylabel("frequency Im(λ)/2π (Hz)")
    ax.set_title(f"Fig. 5: eigenvalues in the complex plane, {MU_L} = {g(sw['from'])} (o) to {g(sw['to'])} (□)")
    ax.legend(fontsize=8)
    fig.savefig(path(pngs[2]))
    plt.close(fig)

    cd, pd = "+".join(sw["critical_dofs"]), "+".join(sw["partner_dofs"])
    tr = HOPF.get("transversality")
    add(pngs[0], "Fig. 3", caps[0],
        f"Two eigenvalues coalesce in frequency as {MU_L} grows; the system is unstable above {MU_L}0 = "
        f"{PAPER['mu0']} with an unstable mode near {g(PAPER['frequency_hz'])} Hz.",
        f"Same mechanism, another frequency: the critical mode (dominant DOFs {cd}, "
        f"{g(sw['critical_frequency_first_hz'])} Hz at {MU_L} = {g(sw['from'])}) couples with its partner ({pd}, "
        f"{g(sw['partner_frequency_first_hz'])} Hz); the critical one crosses at f0 = {g(F0)} Hz, {MU_L}0 = {g(MU0)}. "
        f"The paper's 480 Hz is not reproducible from its printed data (errata 9, docs/model.md: the stator torsion "
        f"coupled with the in-phase axial mode).", [sw["file"]])
    add(pngs[1], "Fig. 4", caps[1],
        f"One real part crosses zero at {MU_L}0 (stable below, unstable above); its partner becomes more damped.",
        f"Same picture: Re(λ) of the {cd} mode crosses zero at {MU_L}0 = {g(MU0, 6)} with slope "
        f"dσ/d{MU_L} = {g(tr)} 1/s ({HOPF.get('direction', '')}).", [sw["file"]])
    add(pngs[2], "Fig. 5", caps[2],
        "The two coalescing eigenvalues in the complex plane: they approach, then split in real part.",
        f"The same pair from {MU_L} = {g(sw['from'])} to {g(sw['to'])}: the critical branch crosses the imaginary "
        f"axis at {g(F0)} Hz.", [sw["file"]])


# ----------------------------------------------------------------------------- Figs 6-10

MAP_CAPTIONS = {
    "fig06": "Fig. 6. Stable and unstable regions as a function of the friction coefficient and the pressure.",
    "fig07": "Fig. 7. Stable and unstable regions as a function of the friction coefficient and the sprag-slip angle.",
    "fig08": "Fig. 8. Stable and unstable regions as a function of the pressure and the sprag-slip angle.",
    "fig09": "Fig. 9. Stable and unstable regions as a function of friction coefficient and the non-linear stiffness K2.",
    "fig10": "Fig. 10. Stable and unstable regions as a function of the pressure and the non-linear stiffness K2.",
}


def map_figures():
    for m in S.get("maps", []):
        fig_id = m["figure"]
        png = f"{fig_id}_map_{m['x']['name']}_{m['y']['name']}.png"
        cap = MAP_CAPTIONS.get(fig_id, fig_id)
        paper_fig = "Fig. " + str(int(fig_id[3:]))
        if m["status"] != "converged" and not os.path.exists(path(m["file"])):
            placeholder(png, cap, m["message"])
            add(png, paper_fig, cap, "", "map failed: " + m["message"], [])
            continue
        x, y = m["x"], m["y"]
        d = read_csv(m["file"])
        cols = list(d)
        X, Y, s = d[cols[0]], d[cols[1]], d["max_real_part_1_s"]
        sx, sy = axis_scale(x), axis_scale(y)
        X, Y = X / sx, Y / sy
        nx, ny = x["steps"], y["steps"]
        Xg, Yg, Sg = X.reshape(ny, nx), Y.reshape(ny, nx), s.reshape(ny, nx)
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3))
        a.contourf(Xg, Yg, (Sg < 0).astype(float), levels=[-0.5, 0.5, 1.5], colors=["#f4b6b6", "#bfe3bf"])
        bd = read_csv(m["boundary_file"])
        if len(bd.get("branch", [])):
            bc = list(bd)
            for k in np.unique(bd["branch"]):
                sel = bd["branch"] == k
                a.plot(bd[bc[1]][sel] / sx, bd[bc[2]][sel] / sy, "k-", lw=1.6,
                       label="Hopf boundary (continuation)" if k == bd["branch"][0] else None)
        a.plot([x["base"] / sx], [y["base"] / sy], "k*", ms=9, label="base point")
        a.set_xlabel(axis_label(x))
        a.set_ylabel(axis_label(y))
        a.set_xlim(x["from"] / sx, x["to"] / sx)
        a.set_ylim(y["from"] / sy, y["to"] / sy)
        a.text(0.02, 0.97, "green: stable   red: unstable", transform=a.transAxes, va="top", fontsize=8,
               bbox=dict(fc="white", alpha=0.8, lw=0))
        fixed = ", ".join(f"{pname(k)} = {g(v)}" for k, v in m["fixed"].items())
        a.set_title(f"{paper_fig}a: stability in ({pname(x['name'])}, {pname(y['name'])})" +
                    (f" at {fixed}" if fixed else ""))
        a.legend(loc="lower right", fontsize=8)
        lc = read_csv(m["loci_file"])
        if len(lc.get("role", [])):
            lcols = list(lc)
            yvals = lc[lcols[0]]
            for i, yv in enumerate(np.unique(yvals)):
                c = PRESSURE_COLOURS[i % len(PRESSURE_COLOURS)]
                for role, ls in (("critical", "-"), ("partner", "--")):
                    sel = (yvals == yv) & (lc["role"] == role)
                    b.plot(lc["real_part_1_s"][sel], lc["frequency_hz"][sel], color=c, ls=ls, lw=1.4,
                           label=f"{pname(y['name'])} = {g(yv / sy)} {axis_unit(y)} ({role})")
            b.axvline(0, color="k", lw=0.8)
        b.set_xlabel("real part Re(λ) (1/s)")
        b.set_ylabel("frequency Im(λ)/2π (Hz)")
        b.set_title(f"{paper_fig}b: the coalescing pair, {pname(x['name'])} from {g(x['from'] / sx)} to "
                    f"{g(x['to'] / sx)} {axis_unit(x)}", fontsize=9)
        b.legend(fontsize=7)
        fig.savefig(path(png))
        plt.close(fig)
        fr = m.get("boundary_frequency_hz")
        add(png, paper_fig, cap,
            "Stable and unstable regions in two parameters (a) and the eigenvalues in the complex plane (b); "
            "the paper's maps are drawn for its own (480 Hz) instability.",
            f"Grid {x['steps']} x {y['steps']} of the largest real part ({g(100 * m['stable_fraction'], 3)} % of the box "
            f"stable, {m['failed_points']} failed points), boundary traced by continuation: {m['boundary_points']} points "
            + (f"at {g(fr[0])}-{g(fr[1])} Hz" if fr else "") +
            (f"; computed at {fixed} (the paper does not state it)" if fixed else "") +
            f"; {g(m['wall_s'], 3)} s.",
            [m["file"], m["boundary_file"], m["loci_file"]])


# ----------------------------------------------------------------------------- Figs 11-12

def time_history_figure():
    png = "fig11_12_time_history.png"
    cap = ("Figs 11-12. Evolution of the displacements Xs(t) and Xr(t) by using Runge-Kutta 4 (μ = 1.1 μ0).")
    sim = S.get("simulation")
    if not sim or "time_history_file" not in sim:
        placeholder(png, cap, (sim or {}).get("message", "no simulation"))
        add(png, "Figs 11-12", cap, "", "simulation failed", [])
        return
    d = read_csv(sim["time_history_file"])
    names = list(d)[1:]
    fine = read_csv(sim["cycle_file"]) if "cycle_file" in sim else None
    fig, axes = plt.subplots(2, len(names), figsize=(5.5 * len(names), 6.2), squeeze=False)
    for j, c in enumerate(names):
        dn = c.rsplit("_", 1)[0]
        ax = axes[0][j]
        ax.plot(d["t_s"], d[c], color="black", lw=0.4, rasterized=True)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(f"{pname(dn)} ({dof_unit(dn)})")
        ax.set_title(f"Fig. {11 + j}: {pname(dn)}(t), RK4, {MU_L} = {g(FACTOR)} {MU_L}0")
        ax = axes[1][j]
        if fine is not None:
            T = fine["t_s"][-1] - fine["t_s"][0]
            ax.plot(fine["t_s"] * 1e3, fine[dof_col(dn)], **FULL)
            ax.set_xlabel("time within the last period (ms)")
            ax.set_ylabel(f"{pname(dn)} ({dof_unit(dn)})")
            ax.set_title(f"last period ({g(1e3 * T)} ms), {pname(dn)}: half peak-to-peak "
                         f"{g(get(sim, 'half_peak_to_peak', dn))} {dof_unit(dn)}")
    fig.tight_layout()
    fig.savefig(path(png))
    plt.close(fig)
    stop = (f"settled at t = {g(sim['t_final_s'])} s" if sim["settled"] else
            f"run to t = {g(sim['t_final_s'])} s ({'not ' if not sim['settled'] else ''}settled)")
    add(png, "Figs 11-12", cap,
        "RK4 from the perturbed equilibrium at μ = 1.1 μ0: the oscillation grows and saturates on a limit cycle.",
        f"Same method (RK4, step T/800) at {MU_L} = {g(sim['value'])}: {stop}, {sim['steps']} steps in "
        f"{g(sim['wall_s'], 3)} s; cycle at {g(sim['frequency_hz'])} Hz (the paper's run is at its 480 Hz mode); "
        f"growth rate {g(sim['growth_rate_per_s'])} 1/s measured vs {g(sim['linear_growth_rate_per_s'])} 1/s "
        f"linear; min contact stress {g(sim['min_contact_stress_pa'])} Pa "
        f"({'discs separate' if sim['contact_lost'] else 'discs stay in contact'}).",
        [sim["time_history_file"], sim.get("envelope_file", ""), sim.get("cycle_file", "")])


# ----------------------------------------------------------------------------- Figs 13-15, 17-20

def phase_figure(png, paper_fig, cap, dofs, variant, variant_label, style, paper_line):
    cycles = S.get("cycles", {})
    sim = S.get("simulation", {})
    dofs = dofs_present(dofs)
    red = cycles.get(variant, {})
    if not dofs:
        placeholder(png, cap, "the model has none of these DOFs")
        add(png, paper_fig, cap, paper_line, "no such DOFs in this model", [])
        return
    ref = read_csv(sim["cycle_file"]) if "cycle_file" in sim else None
    hb = read_csv(cycles["hb"]["file"]) if "file" in cycles.get("hb", {}) else None
    rd = read_csv(red["file"]) if "file" in red else None
    ncol = min(len(dofs), 4)
    fig, axes = plt.subplots(1, ncol, figsize=(3.6 * ncol, 3.6), squeeze=False)
    for ax, dn in zip(axes[0], dofs):
        q, v = dof_col(dn), vel_col(dn)
        if hb is not None:
            ax.plot(hb[q], hb[v], label=f"full system: harmonic balance H = {get(cycles, 'hb', 'harmonics')}", **HB)
        if ref is not None:
            ax.plot(ref[q], ref[v], label="original system: RK4, last period", **FULL)
        if rd is not None:
            ax.plot(rd[q], rd[v], label=variant_label, **style)
        u = dof_unit(dn)
        ax.set_xlabel(f"{pname(dn)} ({u})")
        ax.set_ylabel(f"d{pname(dn)}/dt ({'1/s' if u == '-' else u + '/s'})")
        ax.ticklabel_format(style="sci", scilimits=(-3, 3))
        ax.set_title(f"{pname(dn)}")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, bbox_to_anchor=(0.5, -0.02))
    fig.suptitle(f"{paper_fig}: limit cycles at {MU_L} = {g(FACTOR)} {MU_L}0 ({'; '.join(pname(d) for d in dofs)})",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path(png))
    plt.close(fig)
    err = get(S, "errors", variant, "vs_integration", "per_dof") or {}
    errh = get(S, "errors", variant, "vs_hb", "per_dof") or {}
    errhb = get(S, "errors", "hb", "vs_integration", "per_dof") or {}
    parts = [f"{pname(d)} {pct(err.get(d))} (vs HB {pct(errh.get(d))})" for d in dofs]
    line = (f"{red.get('variant', variant)}: half peak-to-peak error against the RK4 cycle " + ", ".join(parts) +
            f"; max over the significant DOFs {pct(get(S, 'errors', variant, 'vs_integration', 'max_relative'))} "
            f"({get(S, 'errors', variant, 'vs_integration', 'max_dof', default='')}). Full HB vs RK4: "
            + ", ".join(f"{pname(d)} {pct(errhb.get(d), 2)}" for d in dofs) +
            f". Frequency: reduced {g(red.get('frequency_hz'), 6)} Hz, HB {g(get(cycles, 'hb', 'frequency_hz'), 6)} Hz, "
            f"RK4 {g(sim.get('frequency_hz'), 6)} Hz. Invariance residual on the cycle {g(red.get('invariance_residual'), 3)}"
            + (" (flagged: out of its depth)" if red.get("out_of_depth") else "") + ".")
    if red.get("status") != "converged":
        line = f"{variant_label}: {red.get('status')}: {red.get('message')}"
    add(png, paper_fig, cap, paper_line, line,
        [f for f in (sim.get("cycle_file"), get(cycles, "hb", "file"), red.get("file"), S.get("amplitudes_file")) if f])


def limit_cycle_figures():
    phase_figure("fig13_15_centre_manifold.png", "Figs 13-15",
                 "Figs 13-15. Xs, Xr and θr limit cycles by using the centre manifold approach (μ = 1.1 μ0); "
                 "— original system, - - centre manifold approach.",
                 ["xs", "xr", "thr"], "reduced_poly", "centre manifold m = 2, polynomial, H = 1", REDUCED_POLY,
                 "The centre manifold reduction (order 2, 31 equations down to 3) against the integrated full "
                 "system: 'a good and sufficient correlation'.")
    groups = [("fig17", "Fig. 17", ["xs", "xr", "ths", "thr"], "Xs, Xr, θs and θr"),
              ("fig18", "Fig. 18", ["pss", "psr", "phis"], "ψs, ψr and φs"),
              ("fig19", "Fig. 19", ["ya", "yb", "za", "zb"], "ya, yb, za and zb"),
              ("fig20", "Fig. 20", ["tha", "thb", "psa", "psb"], "θa, θb, ψa and ψb")]
    for fid, pf, dofs, label in groups:
        phase_figure(f"{fid}_pade_aft_{'_'.join(dofs)}.png", pf,
                     f"{pf}. {label} limit cycles by using the centre manifold, the rational approximants and the "
                     f"alternating frequency/time method (μ = 1.1 μ0); — original system, - - non-linear methods.",
                     dofs, "reduced_pade", "centre manifold m = 2 + Padé [3/2] + AFT H = 1", REDUCED_PADE,
                     "The paper's chain (centre manifold, symmetric off-diagonal Padé [3/2], AFT with H = 1) "
                     "against the integrated system: 'good correlations'.")


# ----------------------------------------------------------------------------- Figs 21-22

def study_figures():
    st = S.get("study")
    groups = [("fig21_study_xs_xr_ths_thr.png", "Fig. 21", ["xs", "xr", "ths", "thr"]),
              ("fig22_study_pss_psr_phis.png", "Fig. 22", ["pss", "psr", "phis"])]
    for png, pf, dofs in groups:
        cap = (f"{pf}. Parametric studies for the {', '.join(pname(d) for d in dofs)} limit cycle amplitudes "
               f"(μ = 1.1 μ0); P = 10, 15, 20 bar.")
        if not st:
            placeholder(png, cap, "no study (the model has no pressure P)")
            add(png, pf, cap, "", "not computed", [])
            continue
        dofs = dofs_present(dofs)
        d = read_csv(st["cycles_file"])
        pressures = np.unique(d["P_Pa"])
        fig, axes = plt.subplots(1, len(dofs), figsize=(3.6 * len(dofs), 3.7), squeeze=False)
        for ax, dn in zip(axes[0], dofs):
            for i, P in enumerate(pressures):
                c = PRESSURE_COLOURS[i % len(PRESSURE_COLOURS)]
                for method, ls, lw, lab in (("hb", "-", 1.5, "full HB"), ("reduced_pade", "--", 1.1, "reduced chain"),
                                            ("hb_unilateral", ":", 1.8, "full HB, unilateral contact")):
                    sel = (d["P_Pa"] == P) & (d["method"] == method)
                    if sel.any():
                        ax.plot(d[dof_col(dn)][sel], d[vel_col(dn)][sel], color=c, ls=ls, lw=lw,
                                label=f"P = {g(P / 1e5)} bar, {lab}")
            u = dof_unit(dn)
            ax.set_xlabel(f"{pname(dn)} ({u})")
            ax.set_ylabel(f"d{pname(dn)}/dt ({'1/s' if u == '-' else u + '/s'})")
            ax.ticklabel_format(style="sci", scilimits=(-3, 3))
            ax.set_title(pname(dn))
        handles, labels = axes[0][0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, bbox_to_anchor=(0.5, -0.02))
        fig.suptitle(f"{pf}: limit cycles at {MU_L} = {g(FACTOR)} {MU_L}0(P), full system (solid) and the paper's "
                     f"chain (dashed)", fontsize=10)
        fig.tight_layout(rect=(0, 0.12, 1, 1))
        fig.savefig(path(png))
        plt.close(fig)
        parts = []
        for p in st["points"]:
            head = f"{g(p['P_Pa'] / 1e5)} bar: {MU_L}0 = {g(p.get('critical_value'))}"
            if get(p, "hb", "status") != "converged":
                parts.append(f"{head}, no full-HB cycle ({get(p, 'hb', 'status')}: {get(p, 'hb', 'message')})")
                continue
            amp = get(p, "hb", "half_peak_to_peak") or {}
            e = get(p, "reduced_vs_hb", "per_dof")
            text = (f"{head}, f = {g(get(p, 'hb', 'frequency_hz'))} Hz, " +
                    ", ".join(f"{pname(dn)} {g(amp.get(dn), 3)} {dof_unit(dn)}" for dn in dofs[:2]))
            crit = get(p, "hb", "criticality")
            margin = get(p, "hb", "contact_margin")
            text += f", {crit} Hopf point, contact margin {g(margin, 3)}"
            if get(p, "hb", "contact_lost"):
                ua = get(p, "hb_unilateral", "half_peak_to_peak") or {}
                text += (" — the discs separate during the cycle, where the polynomial law pulls; with the unilateral "
                         "law (no force in tension, dotted): " +
                         (", ".join(f"{pname(dn)} {g(ua.get(dn), 3)} {dof_unit(dn)}" for dn in dofs[:2])
                          if get(p, "hb_unilateral", "status") == "converged"
                          else f"not computed ({get(p, 'hb_unilateral', 'status', default='fast report')})"))
            if e:
                text += " (reduced chain " + ", ".join(f"{pname(dn)} {pct(e.get(dn), 2)}" for dn in dofs[:2]) + ")"
            else:
                text += (f" (reduced chain: {get(p, 'reduced_pade', 'status')}: "
                         f"{get(p, 'reduced_pade', 'message')})")
            parts.append(text)
        add(png, pf, cap,
            "The limit cycles at 1.1 μ0 for three pressures (μ0 from Table 2): the amplitudes change with P, "
            "'a complex problem'.",
            "Full-system HB cycles (solid) and the paper's chain (dashed) at each pressure. " + "; ".join(parts) + ".",
            [st["cycles_file"], st["amplitudes_file"]])


# ----------------------------------------------------------------------------- fold of cycles

def fold_figure():
    png = "fig23_nonlinear_boundary.png"
    cap = (f"Non-linear stability boundary (not in the paper): the Hopf curve {MU_L}0(P) and the fold of cycles "
           f"{MU_L}f(P) past the generalised Hopf point; shaded: the equilibrium is stable but a cycle of finite "
           "amplitude coexists.")
    fc = S.get("fold_of_cycles")
    if not fc or not os.path.exists(path(fc["hopf_curve_file"])):
        placeholder(png, cap, "not computed (the model has no pressure P)")
        add(png, "—", cap, "", "not computed", [])
        return
    h = read_csv(fc["hopf_curve_file"])
    f = read_csv(fc["file"]) if os.path.exists(path(fc["file"])) else None
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.4))
    ok = h["status"] == "converged"
    sub = ok & (h["lyapunov_coefficient"] > 0)
    ax.plot(h[f"{MU}0"][ok], h["P_Pa"][ok] / 1e5, "k-", lw=1.4, label=f"Hopf curve {MU_L}0(P)")
    ax.plot(h[f"{MU}0"][sub], h["P_Pa"][sub] / 1e5, "k.", ms=4, label="subcritical Hopf points")
    if f is not None and len(f["P_Pa"]):
        ax.plot(f[MU], f["P_Pa"] / 1e5, "r-", lw=1.6, label=f"fold of cycles {MU_L}f(P)")
        order = np.argsort(f["P_Pa"])
        p_f = f["P_Pa"][order]
        m0 = np.interp(p_f, h["P_Pa"][ok], h[f"{MU}0"][ok])
        ax.fill_betweenx(p_f / 1e5, f[MU][order], m0, color="tab:red", alpha=0.2,
                         label="stable equilibrium + finite cycle (squeal after a disturbance)")
        bx.plot(p_f / 1e5, 100 * (m0 - f[MU][order]) / m0, "r-", lw=1.6)
        bx.set_xlabel("P (bar)")
        bx.set_ylabel(f"({MU_L}0 - {MU_L}f) / {MU_L}0 (%)")
        bx.set_title("how far below the linear threshold squeal can persist", fontsize=9)
    for gh in fc.get("generalized_hopf", []):
        ax.plot(gh["critical_value"], gh["P_Pa"] / 1e5, "bo", ms=6, label=f"generalised Hopf point, {g(gh['P_Pa'] / 1e5)} bar")
    ax.set_xlabel(f"{MU_L}")
    ax.set_ylabel("P (bar)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path(png))
    plt.close(fig)
    gh = fc.get("generalized_hopf", [])
    where = (f"the Hopf point turns subcritical at P = {g(gh[0]['P_Pa'] / 1e5)} bar ({MU_L} = {g(gh[0]['critical_value'], 6)})"
             if gh else "no generalised Hopf point in 5-30 bar")
    add(png, "—", cap, "",
        f"{where}. Above it the brake can squeal with the equilibrium linearly stable: between the fold of cycles and "
        f"the Hopf curve a finite disturbance starts a large cycle, so the complex-eigenvalue analysis alone is unsafe "
        f"there. Fold of cycles by the minimally extended system on the full-system harmonic balance "
        f"(H = {fc.get('harmonics')}): {fc['message']}.",
        [fc["hopf_curve_file"], fc["file"]])


# ----------------------------------------------------------------------------- branch

def branch_figure():
    png = "fig_branch_limit_cycles.png"
    cap = ("Limit-cycle branch (not in the paper): half peak-to-peak amplitude and frequency of the cycle against "
           f"{MU_L}/{MU_L}0, full-system harmonic balance continued from the Hopf point, with Floquet stability, "
           "against the paper's reduced chain and the RK4 integration.")
    br = S.get("branch")
    red = S.get("branch_reduced")
    sim = S.get("simulation", {})
    dn = "xs" if dofs_present(["xs"]) else S["dofs"][0]["name"]
    qc = dof_col(dn)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    if br and os.path.exists(path(br["file"])):
        d = read_csv(br["file"])
        if len(d[MU]) > 0:
            ratio = d[f"{MU}_over_{MU}0"]
            stable = d["stable"] > 0.5
            for arr, ax in ((d[qc], a), (d["frequency_hz"], b)):
                # Segment by segment: solid where both ends are stable cycles (Floquet), dotted otherwise.
                for i in range(len(ratio) - 1):
                    st = stable[i] and stable[i + 1]
                    ax.plot(ratio[i:i + 2], arr[i:i + 2], "k-" if st else "k:", lw=1.6)
                ax.plot([], [], "k-", lw=1.6, label="full HB branch (H = %d), stable" % br["harmonics"])
                ax.plot([], [], "k:", lw=1.6, label="full HB branch, unstable")
            a.plot([1.0], [0.0], "ko", ms=5, label=f"Hopf point ({MU_L}0 = {g(br['critical_value'])})")
            for bif in br.get("bifurcations", []):
                a.axvline(bif["factor"], color="tab:orange", lw=1, ls="-.")
                a.annotate(bif["type"], (bif["factor"], 0.03), xycoords=("data", "axes fraction"), fontsize=7,
                           rotation=90, ha="right", va="bottom")
    if red and os.path.exists(path(red["file"])):
        d = read_csv(red["file"])
        for variant, st, lab in (("reduced_pade", dict(color="tab:red", ls="--", marker="o"), "m=2 + Padé [3/2], H=1"),
                                 ("reduced_poly", dict(color="tab:purple", ls="-.", marker="^"), "m=2 polynomial, H=1"),
                                 ("hb", dict(color="k", ls="-", marker="s"), "full HB")):
            sel = (d["variant"] == variant) & (d["status"] == "converged")
            if sel.any():
                a.plot(d["factor"][sel], d[qc][sel], label=lab, ms=4, lw=1.2, **st)
                b.plot(d["factor"][sel], d["frequency_hz"][sel], label=lab, ms=4, lw=1.2, **st)
    if get(sim, "half_peak_to_peak", dn) is not None and sim.get("critical_value"):
        fr = sim["value"] / sim["critical_value"]
        a.plot([fr], [sim["half_peak_to_peak"][dn]], "D", color="tab:green", ms=7, label="RK4 integration")
        b.plot([fr], [sim["frequency_hz"]], "D", color="tab:green", ms=7, label="RK4 integration")
    for c in (br or {}).get("checks", []):
        a.plot([c["factor"]], [c["integration_half_peak_to_peak"].get(dn, np.nan)], "x", color="tab:green", ms=8,
               label="adaptive integration check")
    a.set_xlabel(f"{MU_L} / {MU_L}0 (-)")
    a.set_ylabel(f"{pname(dn)} half peak-to-peak ({dof_unit(dn)})")
    b.set_xlabel(f"{MU_L} / {MU_L}0 (-)")
    b.set_ylabel("cycle frequency (Hz)")
    a.set_title(f"amplitude of {pname(dn)} along the branch")
    b.set_title("frequency along the branch")
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path(png))
    plt.close(fig)
    if br:
        bifs = ", ".join(f"{x['type']} at {g(x['factor'])} {MU_L}0" for x in br.get("bifurcations", [])) or "none"
        checks = "; ".join(f"at {g(c['factor'])} {MU_L}0 the integration differs by {pct(c['max_relative_difference'], 2)}"
                           + (f", the reduced chain by {pct(c['reduced_max_relative_difference'], 3)}"
                              if "reduced_max_relative_difference" in c else "") for c in br.get("checks", []))
        line = (f"{br['status']}: {br['points']} cycles (H = {br['harmonics']}) from {MU_L}0 to {g(br['to_factor'])} {MU_L}0, "
                f"{br['stable_points']} stable; bifurcations: {bifs}; worst trivial Floquet multiplier error "
                f"{g(br['max_trivial_error'], 2)}. {checks}. {g(br['total_s'], 3)} s.")
    else:
        line = "The branch was not computed in this run (--no-branch or no Hopf point)."
    add(png, "(branch)", cap,
        "The paper has no branch: it computes single cycles at 1.1 μ0 (and claims good agreement of the reduced chain).",
        line + " The reduced chain's amplitudes depart from the branch as μ grows (docs/method.md section 13, errata 16).",
        [f for f in ((br or {}).get("file"), (red or {}).get("file")) if f])


# ----------------------------------------------------------------------------- tables

def table1_html():
    t = S.get("table1")
    if not t:
        return "<p>Table 1 not computed (the reduced chain failed).</p>"
    rows = []
    for k in range(5):
        cells = [f"V<sub>{k}</sub>"]
        for H in ("H1", "H2"):
            ours = t.get(H, [])
            pap = PAPER["table1"][H][k]
            if k < len(ours):
                re, im = ours[k]
                cells.append(f"{re:+.4e} {'+' if im >= 0 else '−'} {abs(im):.4e} i<br>"
                             f"{re:+.4e} {'−' if im >= 0 else '+'} {abs(im):.4e} i")
            else:
                cells.append("0")
            cells.append(f"{pap[0]:+.4f} {'+' if pap[1] >= 0 else '−'} {abs(pap[1]):.4f} i")
        rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return ("<table><tr><th>vector</th><th>whirl, H = 1 (vc1; vc2)</th><th>paper, H = 1 (vc1)</th>"
            "<th>whirl, H = 2 (vc1; vc2)</th><th>paper, H = 2 (vc1)</th></tr>" + "".join(rows) + "</table>"
            "<p>V<sub>0</sub> is the mean, V<sub>1</sub>, V<sub>2</sub> the cosine and sine coefficients of the first "
            "harmonic, V<sub>3</sub>, V<sub>4</sub> those of the second, of vc = (vc1, vc2 = conj vc1) on the centre "
            "manifold (m = 2, Padé [3/2]). The magnitudes are not comparable: the coefficients depend on the "
            "normalisation of the critical eigenvector, which the paper does not state (errata 13); whirl's is unit "
            "2-norm in state space with the largest component real (docs/method.md section 13). Compare the physical "
            f"amplitudes of Figs 17-20 instead. Data: <a href='{t['file']}'>{t['file']}</a>.</p>")


def table2_html():
    st = S.get("study")
    if not st:
        return "<p>Table 2 not computed (the model has no pressure P).</p>"
    paper = {round(p["P_bar"]): p["mu0"] for p in PAPER["table2"]}
    rows = []
    for p in st["points"]:
        bar = p["P_Pa"] / 1e5
        pv = paper.get(round(bar))
        rows.append(f"<tr><td>{g(bar)}</td><td>{g(p.get('critical_value'), 5)}</td><td>{g(pv) if pv else '—'}</td>"
                    f"<td>{g(p.get('frequency_hz'), 5)}</td><td>{g(PAPER['frequency_hz'])} (at 10 bar)</td></tr>")
    return ("<table><tr><th>pressure (bar)</th><th>whirl μ0</th><th>paper μ0</th><th>whirl f0 (Hz)</th>"
            "<th>paper f0 (Hz)</th></tr>" + "".join(rows) + "</table>"
            "<p>μ0 at 10 bar matches the paper; the frequency and the 15/20 bar values do not. docs/model.md and errata 9: "
            "no consistent reading of the printed equations gives 480 Hz together with Table 2; on the stated masses, "
            "K_rr and contact stiffness the instability is the coalescence of the stator torsion with the in-phase "
            "axial mode, near 171 Hz. whirl reports its own numbers and never tunes toward the paper's. "
            f"Data: <a href='{st['table2_file']}'>{st['table2_file']}</a>.</p>")


# ----------------------------------------------------------------------------- page

def write_index():
    esc = html.escape
    parts = [f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>whirl report: {esc(S['model'])}</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;color:#222}}
section{{border-top:1px solid #ccc;margin-top:1.5em;padding-top:.5em}} img{{max-width:100%}}
.cap{{font-style:italic;color:#444}} .paper{{color:#555}} table{{border-collapse:collapse;margin:.5em 0}}
td,th{{border:1px solid #bbb;padding:3px 8px;font-size:90%;text-align:right}} .bad{{color:#b00}}
.fig{{display:flex;gap:1em;align-items:flex-start}} .fig img{{flex:3;min-width:0}} .fig div{{flex:2}}</style></head><body>
<h1>whirl reproduction report: {esc(S['model'])}</h1>
<p>Sinou, Thouverez &amp; Jezequel, <i>Non-linear stability analysis of a complex rotor/stator contact system</i>:
every figure group of the paper, recomputed by whirl on the model <b>{esc(S['model'])}</b>
({esc(S.get('model_description', ''))}). Generated {esc(S['generated'])}{' with <b>--fast</b> (coarse grids, short runs)' if S['fast'] else ''};
computations {g(S['data_wall_s'], 3)} s. Line conventions as in the paper: the original (full) system solid, the reduced
methods dashed. Every number below comes from <a href="summary.json">summary.json</a> and the CSV files of this run;
the paper's values are labelled as such.</p>
<p><b>Hopf point</b> at the base parameters: {esc(MU_L)}0 = {g(MU0, 6)} (paper: {PAPER['mu0']}), f0 = {g(F0, 5)} Hz
(paper: about {g(PAPER['frequency_hz'])} Hz), {esc(HOPF.get('direction', ''))}; dominant DOFs of the critical mode:
{esc(', '.join(f"{d['dof']} ({g(100 * d['share'], 2)} %)" for d in HOPF.get('critical_mode_dofs', [])))}.</p>"""]
    failed = [s for s in S.get("stages", []) if s["status"] != "converged"]
    if failed:
        parts.append("<p class='bad'>Stages that did not converge: " +
                     "; ".join(f"{esc(s['name'])}: {esc(s['status'])} ({esc(s['message'])})" for s in failed) + "</p>")
    parts.append("<h2>Contents</h2><ol>" + "".join(f"<li><a href='#{f['png']}'>{esc(f['paper'])}</a>: "
                                                    f"{esc(f['caption'][:90])}</li>" for f in FIGURES) +
                 "<li><a href='#tables'>Tables 1-2</a></li></ol>")
    for f in FIGURES:
        data = ", ".join(f"<a href='{esc(x)}'>{esc(x)}</a>" for x in f["data"] if x)
        parts.append(f"""<section id="{esc(f['png'])}"><h2>{esc(f['paper'])}</h2><div class="fig">
<img src="{esc(f['png'])}" alt="{esc(f['caption'])}"><div><p class="cap">Paper: {esc(f['caption'])}</p>
<p class="paper"><b>What the paper shows:</b> {esc(f['paper_line'])}</p><p><b>whirl:</b> {esc(f['whirl_line'])}</p>
<p>Data: {data}</p></div></div></section>""")
    parts.append(f"<section id='tables'><h2>Table 1: vectors of the harmonic coefficients</h2>{table1_html()}"
                 f"<h2>Table 2: friction coefficient at the Hopf point</h2>{table2_html()}</section>")
    rows = "".join(f"<tr><td style='text-align:left'>{esc(s['name'])}</td><td>{esc(s['status'])}</td>"
                   f"<td>{g(s['wall_s'], 3)}</td><td style='text-align:left'>{esc(s['message'][:160])}</td></tr>"
                   for s in S.get("stages", []))
    cmds = []
    for key, val in (("hopf", HOPF), ("sweep", S.get("sweep", {})), ("simulation", S.get("simulation", {})),
                     ("study", S.get("study", {}))):
        if val and val.get("command"):
            cmds.append(f"<li>{esc(key)}: <code>whirl {esc(' '.join(val['command']))}</code></li>")
    for k, v in S.get("cycles", {}).items():
        if v.get("command"):
            cmds.append(f"<li>{esc(k)}: <code>whirl {esc(' '.join(v['command']))}</code></li>")
    for m in S.get("maps", []):
        cmds.append(f"<li>{esc(m['figure'])}: <code>whirl {esc(' '.join(m['command']))}</code></li>")
    parts.append(f"<section><h2>Stages</h2><table><tr><th>stage</th><th>status</th><th>wall (s)</th><th>message</th></tr>"
                 f"{rows}</table><h3>The same computations, one command each</h3><ul>{''.join(cmds)}</ul></section>")
    parts.append("</body></html>")
    with open(path("index.html"), "w") as f:
        f.write("\n".join(parts))


def main():
    eigen_figures()
    map_figures()
    time_history_figure()
    limit_cycle_figures()
    study_figures()
    fold_figure()
    branch_figure()
    write_index()
    if not QUIET:
        print(f"make_report.py: {len(FIGURES)} figures and index.html in {DIR}", file=sys.stderr)


if __name__ == "__main__":
    main()
