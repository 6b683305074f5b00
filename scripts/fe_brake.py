#!/usr/bin/python3
"""Finite-element pad-on-disc brake generator for whirl (CalculiX matrices).

    /usr/bin/python3 scripts/fe_brake.py --dofs 2000 --out out/fe2k [--pads 1|2] [--variant cycle-check]
                     [--pad-mesh-ratio 1.5] [--order 2] [--segment]
    /usr/bin/python3 scripts/fe_brake.py --dofs 2000 --out out/disc --free-disc

Geometry (SI units, m): an annular steel disc ri <= r <= ro, 0 <= z <= h, rotating
about +z, clamped at r = ri (every DOF of the inner-edge nodes).  Pad 1 is an annular
sector rp <= r <= ro, |theta| <= pad_angle/2, on the top face: a friction lining
h <= z <= h + tl and a steel backplate h + tl <= z <= h + tl + tb (tp = tl + tb);
pad 2 (--pads 2) the mirror image under the bottom face (-tp <= z <= 0).  Each pad's
back face has its in-plane DOFs (x, y) fixed (caliper abutment); the normal DOF is
free, the hydraulic pressure pushes it onto the disc.

The mesh is structured (r, theta, z), made by gmsh (scripts/fe_mesh.py: transfinite
quadrilateral patches extruded in layers, 8-node hexahedra C3D8): the pad footprint uses
the disc's r/theta grid lines, so the pad contact-face nodes coincide with disc face nodes
(separate node ids, paired by position by scripts/contact_pairs.py).  With
--pad-mesh-ratio R (not 1) the pad has round(R x) of the x radial and angular cells the
disc has under it: its contact-face nodes do not coincide with the disc's, and each is
paired with the disc face it lies on (node to surface, contact_pairs.surface_pairs).
With --order 2 the elements are quadratic, 20-node hexahedra C3D20 (fe_mesh.serendipity:
a node at the middle of each edge), which do not lock in bending as C3D8 does; the contact
faces then have 8 nodes, and the DOFs of a mesh about 3.6 times as many.  With --segment
the pairs are surface to surface (contact_pairs.segment_pairs): one per 2 x 2 Gauss point
of each pad face, the pad face's nodes and the disc face's with their shape functions there,
consistent on the quadratic faces, where a nodal pair at a corner must pull.

Outputs in --out DIR:
  brake.inp           the CalculiX deck (*FREQUENCY, SOLVER=MATRIXSTORAGE)
  brake.sti/.mas/.dof stiffness, mass, DOF list written by CalculiX (kept)
  load.mtx            consistent nodal forces per unit pressure (N/Pa), .dof order
  contact_pairs.csv   node_a (pad), node_b (disc), area (m^2), n (pad -> disc), t (e_theta);
                      with --pad-mesh-ratio: node_a, the disc face's 4 nodes (8 with --order 2) and
                      weights, area, n, t; with --segment: a row per Gauss point of the pad's
                      faces, the pad face's nodes and weights, then the disc face's, area, n, t
  model.toml          the whirl model file
With --free-disc instead: the disc alone, a normal *FREQUENCY run (CalculiX's own
eigenfrequencies -> free_disc_frequencies.json) plus the MATRIXSTORAGE run.

CalculiX 2.20 MATRIXSTORAGE output, as observed on 1-element tests (C3D8, C3D8I):
  * brake.sti / brake.mas: one entry per line, "row col value" (format like
    "12 13  4.9358974358974e+10"), 1-based equation numbers, only row <= col (the
    UPPER triangle incl. the diagonal), listed column by column (col ascending,
    row ascending within a column).  Structural zeros of the sparsity pattern are
    written explicitly (e.g. the mass couplings between x and y are "0.0000000000000e+00").
  * brake.dof: one line per equation, "node.direction" (e.g. "12.3"), line i = equation i.
  * Fixed DOFs (*BOUNDARY, homogeneous) are REMOVED individually: fixing only
    direction 3 of a node removes only "node.3".  Nodes belonging to no element do not
    appear.  C3D8I would add 3 internal nodes per element (with mass); we use C3D8.
  * The run stops after writing the matrices (no eigen solution); the other files
    (.frd, .dat, .cvg, .sta, .12d) are empty or tiny and are deleted here.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np

import contact_pairs   # scripts/contact_pairs.py: the pairs of the friction interface
import fe_mesh         # scripts/fe_mesh.py: the structured hexahedral mesh, by gmsh

# ---------------------------------------------------------------- default design
# Disc (steel), pad (friction material); lengths m, moduli Pa, densities kg/m^3.
GEOM = dict(ri=0.06, ro=0.15, h=0.015, rp=0.10, tl=0.006, tb=0.004, pad_angle_deg=40.0)
GEOM["tp"] = GEOM["tl"] + GEOM["tb"]
DISC_MAT = dict(E=210e9, nu=0.3, rho=7850.0)
PAD_MAT = dict(E=2e9, nu=0.25, rho=2500.0)      # lining; the backplate is DISC_MAT
# Contact law N(g) = K1 g + K2 g^2 + K3 g^3 (Pa, g in m): the paper's shape (all K_i > 0,
# hardening) scaled so that the law carries P_REF at the gap g_ref, the K1/K2/K3 terms
# carrying the shares of it.  Rayleigh damping: the damping ratio zeta at F1 and F2.
#
# The default design: the squeal mode coupling in 0-8 kHz.  The law (2 um, shares
# 0.5/0.3/0.2: tangent 8.5e11 Pa/m, of the order of the lining's E/tl = 3.3e11 Pa/m), the
# steel backplate and the 2 GPa lining keep g > 0 statically up to mu = 0.7 on 1e4 DOFs.
# Pad angle 40 deg, not 45: a 45 deg pad spans whole half-wavelengths of the 4- and
# 8-nodal-diameter doublets, which the pad then hardly splits.  In 0-8 kHz the first
# crossing is the coupling of a disc doublet near 4-5 kHz (mu0 0.60 at 1077 DOFs, 0.5 on
# finer meshes; docs/fe-convergence.md).  Over all frequencies the coarse meshes have a
# dense spectrum of disc/pad modes at 10-20 kHz that couple by friction at lower mu (a
# 15 kHz one at mu 0.18 on the smallest mesh), whose cycles open the contact: the
# reduced cycle cannot be checked against the full time integration there.
#
# The variant `--variant cycle-check` (tuned with scripts/fe_design_scan.py: dense
# eigenvalues of the whole first-order pencil, every frequency, and the criticality from
# `whirl limit-cycle`) makes the first crossing over all frequencies usable on the
# smallest mesh, for that check (scripts/fe_cycle_check.py):
#  * zeta = 0.02 (not 0.006): 3.4 % at 15 kHz moves the 10-20 kHz couplings' Hopf points
#    above mu = 0.35 and spreads them apart (with 1.5 % the next crossing follows at
#    1.18 mu0); it also damps every crossing below 8 kHz away for mu <= 1.5;
#  * g_ref = 3 um, shares 0.45/0.05/0.5: the same tangent at g_ref (6.8e11 Pa/m), but a
#    small quadratic term, which pushed this crossing towards subcritical and opened the
#    contact on the cycle (least stress at 1.05 mu0 on 1077 DOFs, reduced chain: 29 kPa
#    with 0.5/0.3/0.2, -407 kPa with 0.7/0.3/0, 206 kPa with 0.45/0.05/0.5).
# At 1077 DOFs its first Hopf point over all eigenvalues is mu0 = 0.3545 at 15.35 kHz, a
# mode coupling (a disc mode at 15.27 kHz and a pad-borne one at 15.53 kHz coalesce near
# mu = 0.15-0.2), transversality 1.18e4 1/s, growth 206 1/s at 1.05 mu0 (2.1e-3 omega), no
# other unstable pair up to 1.2 mu0 (the next: 13.3 kHz at 1.24 mu0), supercritical, every
# pair closed on the cycle.  The crossing belongs to the coarse mesh, not the brake: in
# 0-20 kHz the first one is 13.5 kHz at mu 0.270 on 3647 DOFs, 12.4 kHz at 0.348 on 9449.
# Variants that did not work (969 DOFs, 1 element through the disc, shares 0.5/0.3/0.2):
# g_ref 10-30 um (soft contact: pad-on-contact couplings at 5.7-9.2 kHz, strong but
# subcritical for every share tried); g_ref 3.5 um (12.9 kHz first, subcritical); pad
# angle 35 deg (mu0 0.25, contact opens); lining 4 GPa (contact opens), 1 GPa (a 20 kHz
# crossing with l1 ~ 0).
#
# Both: at least 2 elements through the disc (C3D8 locks in bending with one); the
# smallest mesh (--dofs 1000) has 1077 DOFs.
P_REF = 1.0e6      # Pa, nominal hydraulic pressure
F1, F2 = 1000.0, 8000.0   # Hz, where the Rayleigh damping has the ratio zeta
DESIGNS = {"default": dict(g_ref=2.0e-6, shares=(0.5, 0.3, 0.2), zeta=0.006),
           "cycle-check": dict(g_ref=3.0e-6, shares=(0.45, 0.05, 0.5), zeta=0.02)}
MIN_LAYERS = dict(nz=2, nzl=1, nzb=1)   # least elements through the disc, lining, backplate


def law_coefficients(design):
    """K1, K2, K3 such that K_i g_ref^i = share_i P_REF (sum = P_REF)."""
    return tuple(s * P_REF / design["g_ref"] ** (i + 1) for i, s in enumerate(design["shares"]))


def rayleigh(design):
    w1, w2 = 2 * math.pi * F1, 2 * math.pi * F2
    return 2 * design["zeta"] * w1 * w2 / (w1 + w2), 2 * design["zeta"] / (w1 + w2)


# ---------------------------------------------------------------- mesh
def divisions(e, g):
    """Mesh divisions for a target element edge e (m)."""
    nr1 = max(1, round((g["rp"] - g["ri"]) / e))
    nr2 = max(1, round((g["ro"] - g["rp"]) / e))
    # nt: a multiple of `step` so that the pad spans a whole number of cells
    step = 360 // math.gcd(360, round(g["pad_angle_deg"]))
    step *= 2 if step % 2 else 1
    nt = step * max(max(1, 24 // step), round(2 * math.pi * 0.5 * (g["rp"] + g["ro"]) / e / step))
    nz = max(MIN_LAYERS["nz"], round(g["h"] / e))
    nzl = max(MIN_LAYERS["nzl"], round(g["tl"] / e))
    nzb = max(MIN_LAYERS["nzb"], round(g["tb"] / e))
    return dict(nr1=nr1, nr2=nr2, nt=nt, nz=nz, nzl=nzl, nzb=nzb, nzp=nzl + nzb)


def pad_cells(d):
    """The pad's angular cells on the disc's grid: the pad spans m of the disc's nt."""
    return max(1, round(d["nt"] * GEOM["pad_angle_deg"] / 360.0))


def pad_divisions(d, ratio):
    """d with the pad's own radial and angular cell counts (pad_nr, pad_nt), ratio times the
    disc's under the pad (at least 1 each), for a pad mesh that does not match the disc's."""
    d = dict(d)
    d["pad_nr"] = max(1, round(ratio * d["nr2"]))
    d["pad_nt"] = max(1, round(ratio * pad_cells(d)))
    if (d["pad_nr"], d["pad_nt"]) == (d["nr2"], pad_cells(d)):
        sys.exit(f"--pad-mesh-ratio {ratio:g} gives the disc's own {d['nr2']} x {pad_cells(d)} cells under the pad")
    return d


def count_dofs(d, pads, free_disc, order=1):
    """The free DOFs of the mesh of divisions d, with mid-side nodes if order is 2."""
    q = order == 2
    nr, nt, nz = d["nr1"] + d["nr2"], d["nt"], d["nz"]
    # disc, inner ring clamped: per free (r, theta) grid point its corners, the mid-sides of
    # its radial and angular edges on nz + 1 planes, and those of its nz axial edges
    n = 3 * nr * nt * ((nz + 1) * (1 + 2 * q) + nz * q)
    if not free_disc:
        pr, pt = d.get("pad_nr", d["nr2"]), d.get("pad_nt", pad_cells(d))
        plane = (pr + 1) * (pt + 1) + q * (pr * (pt + 1) + (pr + 1) * pt)    # nodes of a plane of the pad
        axial = q * (pr + 1) * (pt + 1) * d["nzp"]                           # mid-sides of its axial edges
        n += pads * (3 * (plane * d["nzp"] + axial) + plane)                # back face: only z free
    return n


def choose_divisions(target, pads, free_disc, order=1):
    best = None
    for e in np.geomspace(0.2, 0.0005, 600):
        d = divisions(e, GEOM)
        n = count_dofs(d, pads, free_disc, order)
        if best is None or abs(math.log(n / target)) < abs(math.log(best[1] / target)):
            best = (d, n)
    return best


# ---------------------------------------------------------------- CalculiX deck
def write_inp(path, mesh, info, free_disc, nmodes=None):
    with open(path, "w") as f:
        f.write("** whirl fe_brake.py: pad-on-disc brake, SI units (m, kg, s, Pa)\n*NODE, NSET=NALL\n")
        # CalculiX reads at most 20 characters per field: 13 digits, tiny values -> 0
        for n, p in enumerate(mesh.xyz, 1):
            f.write(f"{n}," + ",".join(f"{0.0 if abs(c) < 1e-14 else c:.13g}" for c in p) + "\n")
        eid = 1
        for name, els in mesh.elsets.items():
            f.write(f"*ELEMENT, TYPE={'C3D20' if len(els[0]) == 20 else 'C3D8'}, ELSET={name}\n")
            for e in els:
                record = [eid, *e]   # at most 16 values a line, a line that goes on ends in a comma
                f.write(",\n".join(",".join(map(str, record[i:i + 16])) for i in range(0, len(record), 16)) + "\n")
                eid += 1
        nset(f, "CLAMP", info["clamp"])
        for p, pad in enumerate(info["pads"]):
            nset(f, f"BACK{p + 1}", sorted({n for q in pad["back"] for n in q}))
            # the friction interface, for scripts/contact_pairs.py (--a PAD1_CONTACT --b DISC_FACE1)
            nset(f, f"PAD{p + 1}_CONTACT", sorted({n for q in pad["contact"] for n in q}))
            nset(f, f"DISC_FACE{p + 1}", sorted(pad["disc_face"]))
        f.write("*BOUNDARY\nCLAMP,1,3\n")
        for p in range(len(info["pads"])):
            f.write(f"BACK{p + 1},1,2\n")
        f.write("*MATERIAL, NAME=STEEL\n*ELASTIC\n%g,%g\n*DENSITY\n%g\n" % (DISC_MAT["E"], DISC_MAT["nu"], DISC_MAT["rho"]))
        f.write("*SOLID SECTION, ELSET=DISC, MATERIAL=STEEL\n")
        if info["pads"]:
            f.write("*MATERIAL, NAME=PAD\n*ELASTIC\n%g,%g\n*DENSITY\n%g\n" % (PAD_MAT["E"], PAD_MAT["nu"], PAD_MAT["rho"]))
            for p in range(len(info["pads"])):
                f.write(f"*SOLID SECTION, ELSET=LINING{p + 1}, MATERIAL=PAD\n")
                f.write(f"*SOLID SECTION, ELSET=BACKPLATE{p + 1}, MATERIAL=STEEL\n")
        f.write("*STEP\n")
        if nmodes:
            f.write(f"*FREQUENCY\n{nmodes}\n")
        else:
            f.write("*FREQUENCY, SOLVER=MATRIXSTORAGE\n")
        f.write("*END STEP\n")


def nset(f, name, ids):
    f.write(f"*NSET, NSET={name}\n")
    for i in range(0, len(ids), 12):
        f.write(",".join(map(str, ids[i:i + 12])) + "\n")


def run_ccx(out, job):
    env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_STIFFNESS="1", CCX_NPROC_EQUATION_SOLVER="1")
    t0 = time.time()
    r = subprocess.run(["ccx", "-i", job], cwd=out, env=env, capture_output=True, text=True)
    if r.returncode != 0 or "Job finished" not in r.stdout:
        sys.exit(f"ccx -i {job} failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return time.time() - t0


def cleanup(out, job, keep=(".inp", ".sti", ".mas", ".dof")):
    for fn in os.listdir(out):
        stem, ext = os.path.splitext(fn)
        if (stem == job and ext not in keep) or fn.startswith("spooles"):
            os.remove(os.path.join(out, fn))


def read_dof(path):
    nodes, dirs = [], []
    with open(path) as f:
        for line in f:
            a, b = line.split(".")
            nodes.append(int(a))
            dirs.append(int(b))
    return np.array(nodes), np.array(dirs)


def parse_dat_frequencies(path):
    """CalculiX .dat 'E I G E N V A L U E   O U T P U T' table -> list of Hz."""
    freqs, on = [], False
    with open(path) as f:
        for line in f:
            if "E I G E N V A L U E   O U T P U T" in line:
                on = True
                continue
            if on:
                tok = line.split()
                if len(tok) == 5 and re.fullmatch(r"\d+", tok[0]):
                    freqs.append(float(tok[3]))   # MODE EIGENVALUE OMEGA FREQ(cycles/time) IMAG(rad/time)
                elif freqs and not tok:
                    break
    return freqs


# ---------------------------------------------------------------- whirl files
def model_toml(path, ndofs, argv, design):
    K1, K2, K3 = law_coefficients(design)
    alpha, beta = rayleigh(design)
    G_REF, LAW_SHARE, ZETA = design["g_ref"], design["shares"], design["zeta"]
    with open(path, "w") as f:
        f.write(f'''# Generated by scripts/fe_brake.py {' '.join(argv)}
# Contact law N(g) = K1 g + K2 g^2 + K3 g^3 (Pa), g the interpenetration (m).  Shape of
# the paper's cubic law (all K_i > 0, hardening), scaled to a micrometre gap: at
# g_ref = {G_REF:g} m the law carries P = {P_REF:g} Pa, shared {LAW_SHARE[0]}/{LAW_SHARE[1]}/{LAW_SHARE[2]} by
# the K1/K2/K3 terms, i.e. K_i = share_i P / g_ref^i.  Tangent stiffness at g_ref:
# K1 + 2 K2 g + 3 K3 g^2 = {K1 + 2 * K2 * G_REF + 3 * K3 * G_REF ** 2:.3g} Pa/m (lining E/tl = {PAD_MAT["E"] / GEOM["tl"]:.3g} Pa/m).
# Rayleigh: damping ratio {ZETA} at {F1:g} Hz and {F2:g} Hz (less in between).
[model]
name = "fe-brake"
description = "pad-on-disc FE brake, {ndofs} dofs (scripts/fe_brake.py {' '.join(argv)})"
dofs = {ndofs}

[parameters]
mu = {{ value = 0.3, unit = "-", description = "friction coefficient" }}
P  = {{ value = {P_REF:.6e}, unit = "Pa", description = "hydraulic pressure on the pad back" }}
K1 = {{ value = {K1:.6e}, unit = "N/m^3", description = "linear coefficient of the contact stress law N = K1 g + K2 g^2 + K3 g^3 (Pa, g interpenetration in m)" }}
K2 = {{ value = {K2:.6e}, unit = "N/m^4", description = "quadratic coefficient of the contact stress law" }}
K3 = {{ value = {K3:.6e}, unit = "N/m^5", description = "cubic coefficient of the contact stress law" }}
alpha = {{ value = {alpha:.6e}, unit = "1/s", description = "Rayleigh mass coefficient" }}
beta  = {{ value = {beta:.6e}, unit = "s", description = "Rayleigh stiffness coefficient" }}

[matrices]
format = "calculix"
stiffness = "brake.sti"
mass = "brake.mas"
dofs = "brake.dof"
rayleigh = ["alpha", "beta"]     # C = alpha M + beta K
load = "load.mtx"
load_scale = "P"

[[contact_pairs]]
name = "pad-disc"
file = "contact_pairs.csv"
law = ["K1", "K2", "K3"]
friction = "mu"
''')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dofs", type=float, required=True, help="target number of free DOFs (about 1e3 to 1e5)")
    ap.add_argument("--out", required=True, help="output directory (created)")
    ap.add_argument("--pads", type=int, choices=(1, 2), default=1, help="1: pad on the top face; 2: also one under the bottom face")
    ap.add_argument("--free-disc", action="store_true",
                    help="disc alone (clamped inner edge): CalculiX *FREQUENCY run -> free_disc_frequencies.json, plus the matrices")
    ap.add_argument("--modes", type=int, default=20, help="number of CalculiX eigenfrequencies with --free-disc")
    ap.add_argument("--variant", choices=sorted(DESIGNS), default="default",
                    help="contact law and damping: default (the squeal coupling in 0-8 kHz) or cycle-check (the "
                         "first crossing over all frequencies usable on the smallest mesh; see the file's comments)")
    ap.add_argument("--order", type=int, choices=(1, 2), default=1,
                    help="1: linear elements, 8-node hexahedra C3D8 (default); 2: quadratic, 20-node C3D20")
    ap.add_argument("--pad-mesh-ratio", type=float, default=1.0,
                    help="the pad's in-plane cells per disc cell under it (default 1: the meshes match on the "
                         "interface, node-to-node pairs); e.g. 1.5: a non-matching pad mesh, node-to-surface pairs")
    ap.add_argument("--segment", action="store_true",
                    help="surface-to-surface pairs, one per 2 x 2 Gauss point of the pad's contact faces "
                         "(contact_pairs.segment_pairs) instead of one per node")
    a = ap.parse_args()
    if not a.pad_mesh_ratio > 0:
        sys.exit("--pad-mesh-ratio must be positive")
    if a.free_disc and (a.pad_mesh_ratio != 1.0 or a.segment):
        sys.exit("--pad-mesh-ratio and --segment need a pad (not --free-disc)")
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    d, n_expect = choose_divisions(a.dofs, a.pads, a.free_disc, a.order)
    if a.pad_mesh_ratio != 1.0:
        d = pad_divisions(d, a.pad_mesh_ratio)
        n_expect = count_dofs(d, a.pads, a.free_disc, a.order)
    mesh, info = fe_mesh.build(d, GEOM, a.pads, a.free_disc)
    if a.order == 2:
        fe_mesh.serendipity(mesh, info)
    xyz = np.array(mesh.xyz)
    t_mesh = time.time() - t0
    argv = sys.argv[1:]
    timing = {}
    if a.free_disc:
        write_inp(os.path.join(a.out, "disc_frequency.inp"), mesh, info, True, nmodes=a.modes)
        timing["ccx_frequency_s"] = run_ccx(a.out, "disc_frequency")
        freqs = parse_dat_frequencies(os.path.join(a.out, "disc_frequency.dat"))
        cleanup(a.out, "disc_frequency", keep=(".inp",))
        with open(os.path.join(a.out, "free_disc_frequencies.json"), "w") as f:
            json.dump(dict(source="CalculiX 2.20 *FREQUENCY (disc_frequency.dat)", unit="Hz",
                           divisions=d, frequencies_hz=freqs), f, indent=1)
    write_inp(os.path.join(a.out, "brake.inp"), mesh, info, a.free_disc)
    timing["ccx_matrixstorage_s"] = run_ccx(a.out, "brake")
    cleanup(a.out, "brake")
    dn, dd = read_dof(os.path.join(a.out, "brake.dof"))
    ndofs = len(dn)
    if ndofs != n_expect:
        sys.exit(f"internal error: {ndofs} dofs in brake.dof, expected {n_expect}")
    row = {(int(n), int(k)): i for i, (n, k) in enumerate(zip(dn, dd))}
    if not a.free_disc:
        load = np.zeros(ndofs)
        pairs = []
        for p, pad in enumerate(info["pads"]):
            nz = pad["normal"]
            for nid, A in contact_pairs.nodal_areas(xyz, pad["back"], consistent=True).items():
                for k in range(3):
                    if nz[k] != 0:
                        load[row[(nid, k + 1)]] += A * nz[k]     # pushes the pad toward the disc
            faces = contact_pairs.faces_on(xyz, mesh.elsets[f"LINING{p + 1}"], {n for q in pad["contact"] for n in q})
            slots_a = contact_pairs.slots(faces) if a.segment else 0
            if a.segment:
                pairs += contact_pairs.segment_pairs(xyz, faces, contact_pairs.faces_on(xyz, mesh.elsets["DISC"],
                                                                                        pad["disc_face"]))
            elif a.pad_mesh_ratio == 1.0:
                pairs += contact_pairs.pairs(xyz, faces, pad["disc_face"], 1e-9 * GEOM["ro"])   # e_theta about +z
            else:
                pairs += contact_pairs.surface_pairs(xyz, faces, contact_pairs.faces_on(xyz, mesh.elsets["DISC"],
                                                                                        pad["disc_face"]))
        with open(os.path.join(a.out, "load.mtx"), "w") as f:
            f.write("%%MatrixMarket matrix array real general\n")
            f.write(f"% nodal forces per unit hydraulic pressure (N/Pa), rows in brake.dof order\n{ndofs} 1\n")
            f.writelines(f"{v:.16e}\n" for v in load)
        contact_pairs.write_csv(os.path.join(a.out, "contact_pairs.csv"), pairs, slots_a)
        model_toml(os.path.join(a.out, "model.toml"), ndofs, argv, DESIGNS[a.variant])
    summary = dict(dofs=ndofs, target=int(a.dofs), variant=a.variant, order=a.order, divisions=d, nodes=len(xyz),
                   elements=sum(len(e) for e in mesh.elsets.values()),
                   pad_angle_deg=info["pad_angle_deg"], mesh_s=round(t_mesh, 3),
                   **{k: round(v, 3) for k, v in timing.items()})
    if not a.free_disc:
        summary["contact_pairs"] = len(pairs)
        summary["pad_area_m2"] = float(sum(p[-7] for p in pairs))
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
