#!/usr/bin/env python3
"""Finite-element models end to end (docs/fe-models.md), against independent references.

usage: test_fe.py CHECK WHIRL_BINARY SOURCE_DIR

  matrix_market  the two-DOF mode-coupling model written as Matrix Market files by scipy
                 (M, C, K0 and the friction stiffness Kf, K = K0 + mu Kf) with its typed
                 cubic springs on the matrix DOFs: its Hopf point and eigenvalues equal
                 those of the typed model, on the sparse and the dense path.
  fe_brake       the generator's smallest FE brake (numpy mesh, CalculiX matrices): the sparse
                 Hopf point, band eigenvalues, sweep and map agree with the scipy transcription
                 scripts/reference/fe_brake_reference.py, `branch` follows the reduction's
                 cycles in the full DOFs, and the free disc's frequencies from whirl's matrices agree with CalculiX's
                 own *FREQUENCY step.
  surface_pairs  node-to-surface pairs (contact_pairs.py --surface, fe_brake.py --pad-mesh-ratio): the
                 node-to-node pairs on the matching mesh, rigid and linear fields of the disc on a
                 non-matching one, and the non-matching brake's Hopf point against the scipy reference.
  quadratic      the brake of 20-node hexahedra (fe_brake.py --order 2): pairs of its 8-node faces
                 from the deck, on matching and non-matching meshes, its Hopf point against the scipy
                 reference, and the crossing's convergence under refinement (C3D8 locks).
  segment        surface-to-surface pairs (fe_brake.py --segment) on that brake: consistent on both
                 sides, positive contact stress, its Hopf point against the scipy reference, and the
                 first crossing over all frequencies converging under refinement.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import scipy.io
import scipy.sparse as sp

CHECK, WHIRL, SOURCE = sys.argv[1], sys.argv[2], sys.argv[3]
PYTHON = "/usr/bin/python3"
sys.path.insert(0, f"{SOURCE}/scripts")
import contact_pairs  # noqa: E402  (scripts/contact_pairs.py)
failures = []


def run(*args, expect=0):  # expect=None: any exit code
    p = subprocess.run([WHIRL, *args], capture_output=True, text=True, timeout=900)
    if expect is not None and p.returncode != expect:
        print(p.stdout[-3000:], p.stderr[-3000:])
        raise SystemExit(f"whirl {' '.join(args)}: exit {p.returncode}, expected {expect}")
    return p


def check(name, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + name + (f"  ({detail})" if detail else ""))
    if not ok:
        failures.append(name)


def matrix_market():
    mu, k1, k2, kc, c, m = 0.5, 1.0, 1.5, 0.3, 0.05, 1.0  # models/two-dof-mode-coupling.toml
    with tempfile.TemporaryDirectory() as d:
        scipy.io.mmwrite(f"{d}/m.mtx", sp.coo_matrix(np.diag([m, m])), symmetry="symmetric")
        scipy.io.mmwrite(f"{d}/c.mtx", sp.coo_matrix(np.diag([c, c])))
        scipy.io.mmwrite(f"{d}/k0.mtx", sp.coo_matrix(np.array([[k1, 0.0], [kc, k2]])))
        scipy.io.mmwrite(f"{d}/kf.mtx", sp.coo_matrix(np.array([[0.0, -kc], [0.0, 0.0]])))
        with open(f"{d}/dofs.dof", "w") as f:
            f.write("1.1\n2.1\n")
        with open(f"{d}/model.toml", "w") as f:
            f.write(f"""[model]
name = "two-dof-matrices"
[parameters]
mu = {mu}
k3 = 0.5
[matrices]
format = "matrix-market"
dofs = "dofs.dof"
mass = "m.mtx"
damping = "c.mtx"
stiffness = "k0.mtx"
friction_stiffness = "kf.mtx"
friction = "mu"
[[polynomial_spring]]
dofs = ["1.1"]
law = [0.0, 0.0, "k3"]
[[polynomial_spring]]
dofs = ["2.1"]
law = [0.0, 0.0, "k3"]
""")
        typed = json.loads(run("hopf", "-m", "two-dof-mode-coupling", "--json").stdout)
        for solver in ("sparse", "dense"):
            h = json.loads(run("hopf", "-m", f"{d}/model.toml", "--json", "--linear-solver", solver,
                               "--band-max-hz", "1").stdout)
            check(f"matrix-market {solver}: linear_solver and dofs in the JSON",
                  h["linear_solver"] == solver and h["dofs"] == 2)
            check(f"matrix-market {solver}: mu0 equals the typed model's to 1e-10",
                  abs(h["critical_value"] - typed["critical_value"]) <= 1e-10,
                  f"{h['critical_value']!r} vs {typed['critical_value']!r}")
            check(f"matrix-market {solver}: frequency to 1e-9",
                  abs(h["frequency_hz"] - typed["frequency_hz"]) <= 1e-9 * typed["frequency_hz"])
        # study: dense (a diagonal mass) as the typed model; the sparse path would reduce, and a
        # model with typed elements cannot be reduced: invalid input, said before any point.
        st = [json.loads(run("study", "-m", m, "-p", "k3", "--values", "0.5", "--no-cycles", "--json", *extra).stdout)
              for m, extra in (("two-dof-mode-coupling", []), (f"{d}/model.toml", ["--linear-solver", "dense"]))]
        check("matrix-market: study on the dense path equals the typed model's",
              abs(st[0]["points"][0]["critical_value"] - st[1]["points"][0]["critical_value"]) <= 1e-10)
        p = run("study", "-m", f"{d}/model.toml", "-p", "k3", "--values", "0.5", "-q", expect=2)
        check("matrix-market: study on the sparse path refuses a model it cannot reduce", "reduction" in p.stderr,
              p.stderr.strip())
        e_typed = json.loads(run("eigen", "-m", "two-dof-mode-coupling", "--json").stdout)["modes"]
        e_fe = json.loads(run("eigen", "-m", f"{d}/model.toml", "--json", "--band-max-hz", "1").stdout)["modes"]
        want = sorted((x["imag_rad_s"], x["real_part"]) for x in e_typed if x["imag_rad_s"] > 0)
        got = sorted((x["imag_rad_s"], x["real_part"]) for x in e_fe)
        check("matrix-market: the sparse path's eigenvalues equal the typed model's",
              len(want) == len(got) and all(abs(complex(*a) - complex(*b)) <= 1e-9 * abs(complex(*a)) for a, b in zip(want, got)), f"{got} vs {want}")
        # A device named as a matrix file is refused, not read for ever.
        text = open(f"{d}/model.toml").read()
        with open(f"{d}/device.toml", "w") as f:
            f.write(text.replace('dofs = "dofs.dof"', 'dofs = "/dev/zero"'))
        p = run("eigen", "-m", f"{d}/device.toml", expect=2)
        check("matrix files: a device is invalid input", "not a regular file" in p.stderr, p.stderr.strip())
        # A mass matrix given by one triangle in a 'general' file is not read as another matrix.
        scipy.io.mmwrite(f"{d}/m_upper.mtx", sp.coo_matrix(np.array([[m, 0.1], [0.0, m]])))
        with open(f"{d}/upper.toml", "w") as f:
            f.write(text.replace('mass = "m.mtx"', 'mass = "m_upper.mtx"'))
        p = run("eigen", "-m", f"{d}/upper.toml", expect=2)
        check("matrix-market: a mass that is not symmetric is invalid input, naming the key",
              "mass: the matrix is not symmetric" in p.stderr and "upper.toml" in p.stderr, p.stderr.strip())
        # A singular mass on the sparse path: a model this small takes the band's dense QR,
        # which needs M^-1, and says so (it used to be Arnoldi's 1 of 4 eigenvalues).
        scipy.io.mmwrite(f"{d}/m_singular.mtx", sp.coo_matrix(np.diag([m, 0.0])), symmetry="symmetric")
        with open(f"{d}/singular.toml", "w") as f:
            f.write(text.replace('mass = "m.mtx"', 'mass = "m_singular.mtx"'))
        p = run("eigen", "-m", f"{d}/singular.toml", "--linear-solver", "sparse", "--band-max-hz", "1", expect=4)
        check("matrix-market: a singular mass on the sparse path is a failure that says why",
              "the mass matrix is singular" in p.stderr, p.stderr.strip())
        # A malformed file is an error naming its line.
        with open(f"{d}/kf.mtx", "a") as f:
            f.write("3 1 1.0\n")
        p = run("hopf", "-m", f"{d}/model.toml", expect=2)
        check("matrix-market: an entry outside the matrix is invalid input", "kf.mtx" in p.stderr, p.stderr.strip())


def reference_band(d, mu):
    out = subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", d, "--eigen-at", str(mu)],
                         check=True, capture_output=True, text=True, timeout=600).stdout
    return [complex(re, im) for re, im in json.loads(out)["eigenvalues"]]


def band_eigenvalues(d):
    """The band at mu = 0.55 against the reference. On the former 969-DOF mesh two modes sat
    near a coalescence there (4639.43 and 4639.68 Hz), and the band listed them, and a 7081 Hz
    mode, twice (Ritz values of the two shifts 1.5e-8 apart)."""
    ref = reference_band(d, 0.55)
    modes = json.loads(run("eigen", "-m", f"{d}/model.toml", "--set", "mu=0.55", "--json", "-q", "--band-max-hz",
                           "8000").stdout)["modes"]
    got = [complex(m["real_part"], 2 * math.pi * m["frequency_hz"]) for m in modes]
    check("fe brake: the band at mu = 0.55 has the reference's number of modes", len(got) == len(ref),
          f"{len(got)} vs {len(ref)}")
    worst = max(min(abs(g - r) for g in got) / abs(r) for r in ref)
    check("fe brake: every reference eigenvalue is one of the band's to 1e-7", worst <= 1e-7, f"worst {worst:.1e}")


def sweep_and_map(d, mu0):
    """The sparse sweep and map against the reference's band and the Hopf point."""
    ref = reference_band(d, 0.55)
    hi = f"{mu0 + 0.02:.4f}"  # past mu0: the crossing lies in the sweep and the map
    sw = json.loads(run("sweep", "-m", f"{d}/model.toml", "--from", "0.55", "--to", hi, "--steps", "6", "--json",
                        "-q", "--band-max-hz", "8000").stdout)
    check("fe brake: sweep on the sparse path", sw["linear_solver"] == "sparse" and sw["status"] == "converged",
          sw["message"])
    check("fe brake: the sweep's branches are the reference's modes at its first value",
          len(sw["branches"]) == len(ref), f"{len(sw['branches'])} branches vs {len(ref)} modes")
    # the branch that crosses does so between the values around mu0, and only that one
    ends = [(b["real_part"][0], b["real_part"][-1]) for b in sw["branches"]]
    crossing = [b for b, (first, last) in zip(sw["branches"], ends) if None not in (first, last) and first < 0 < last]
    ok = len(crossing) == 1 and all(re is not None and (re > 0) == (mu > mu0)
                                    for mu, re in zip(sw["values"], crossing[0]["real_part"]))
    check("fe brake: one sweep branch crosses, where hopf says", ok, f"{len(crossing)} crossing branch(es)")
    m = json.loads(run("map", "-m", f"{d}/model.toml", "--x", "mu", "--x-from", "0.55", "--x-to", hi,
                       "--x-steps", "2", "--y", "P", "--y-from", "1e6", "--y-to", "1.2e6", "--y-steps", "2",
                       "--no-boundary", "--json", "-q", "--band-max-hz", "8000").stdout)
    top = max(ref, key=lambda l: l.real)
    s = m["max_real_part"][0]
    check("fe brake: the map's sigma_max at (0.55, 1 MPa) is the reference's to 1e-8 |lambda|",
          m["linear_solver"] == "sparse" and abs(s[0] - top.real) <= 1e-8 * abs(top), f"{s[0]} vs {top.real}")
    check(f"fe brake: the map is unstable at ({hi}, 1 MPa), past mu0", s[1] > 0, str(s))


def branch_of_reduction(d):
    """`branch` on an FE model follows its reduction's cycles from the reduction's Hopf point
    (the one `hopf --modes` gives) and maps every point's amplitudes to the full DOFs."""
    reduced = ["--modes", "10"]
    h = json.loads(run("hopf", "-m", f"{d}/model.toml", *reduced, "--json", "-q").stdout)
    with tempfile.TemporaryDirectory() as t:
        b = json.loads(run("branch", "-m", f"{d}/model.toml", *reduced, "-H", "3", "--to-factor", "1.1", "--no-checks",
                           "--json", "-q", "-o", f"{t}/branch.csv").stdout)
        rows = np.genfromtxt(f"{t}/branch.csv", delimiter=",", names=True, dtype=None, encoding=None)
    check("fe brake: branch of the reduction starts at its Hopf point",
          b["status"] == "converged" and abs(b["critical_value"] - h["critical_value"]) <= 1e-10 * h["critical_value"],
          f"{b['status']}: {b['critical_value']} vs {h['critical_value']}")
    check("fe brake: branch reports the reduction and the full model", b["dofs"] == h["dofs"] and
          b["reduction"]["coordinates"] == 11 and len(b["physical"]["largest_half_peak_to_peak"]) == len(b["points"]))
    # hopf --modes once said "dense" in its JSON, and "linear solver: sparse (11 DOFs, ...)" in its text.
    text = run("hopf", "-m", f"{d}/model.toml", *reduced, "-q").stdout.split("\n")[0]
    check("fe brake: hopf --modes and branch --modes take the same path, and say so",
          h["linear_solver"] == b["linear_solver"] == "sparse" and
          text.startswith(f"model fe-brake ({h['dofs']} DOFs), reduced to 11 coordinates (10 modes"), text)
    refused = run("hopf", "-m", f"{d}/model.toml", *reduced, "--linear-solver", "dense", "-q", expect=2)
    check("fe brake: hopf --modes on the dense path is refused, saying why",
          "--modes reduces the model on the sparse path" in refused.stderr, refused.stderr)
    amps = [n for n in rows.dtype.names if n.startswith("amp_")]
    largest = b["physical"]["largest_half_peak_to_peak"]
    ok = len(amps) == h["dofs"] and all(abs(max(row[a] for a in amps) - l["half_peak_to_peak"]) <=
                                        1e-9 * l["half_peak_to_peak"] for row, l in zip(rows, largest))
    check("fe brake: branch CSV has every full DOF, its largest amplitude the JSON's", ok, f"{len(amps)} columns")


def study_of_reductions(d, ref):
    """`study` on an FE model: at each pressure the full model's Hopf point (against the scipy
    reference at that pressure) and the reduction made there, whose Hopf point and cycle are
    those `hopf --modes` and `limit-cycle --modes` give at that pressure."""
    reduced = ["--modes", "10", "-H", "3", "--mu-factor", "1.05"]
    st = json.loads(run("study", "-m", f"{d}/model.toml", "-p", "P", "--values", "1e6,1.2e6", *reduced, "--no-reduced",
                        "--json", "-q", expect=3).stdout)  # 1 MPa: the reduction's Hopf point is subcritical
    ref12 = json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", d, "--json",
                                       "--set", "P=1.2e6"], check=True, capture_output=True, text=True,
                                      timeout=900).stdout)
    full = [p["full_hopf"]["critical_value"] for p in st["points"]]
    check("fe brake: study's full Hopf points are the reference's at 1 and 1.2 MPa to 1e-6",
          st["linear_solver"] == "sparse" and abs(full[0] - ref["mu0"]) <= 1e-6 and abs(full[1] - ref12["mu0"]) <= 1e-6,
          f"{full} vs {ref['mu0']}, {ref12['mu0']}")
    for p in st["points"]:
        at = ["--set", f"P={p['value']}"]
        h = json.loads(run("hopf", "-m", f"{d}/model.toml", "--modes", "10", *at, "--json", "-q").stdout)
        csv = f"{d}/cycle_{p['value']:g}.csv"
        c = json.loads(run("limit-cycle", "-m", f"{d}/model.toml", *reduced, *at, "--json", "-q", "-o", csv,
                           expect=None).stdout)
        if c["status"] == "converged":  # --out: one period of every full DOF (it was not written for FE models)
            x = np.loadtxt(csv, delimiter=",", skiprows=1)[:, 1:]
            half = 0.5 * (x.max(axis=0) - x.min(axis=0))
            big = c["physical"]["half_peak_to_peak"]["max_abs"]
            check(f"fe brake: limit-cycle --out at P = {p['value']} has every full DOF, its largest the JSON's",
                  x.shape[1] == c["dofs"] and abs(half.max() - big) <= 1e-9 * big, f"{x.shape[1]} columns")
        check(f"fe brake: study's reduced Hopf point at P = {p['value']} is hopf --modes'",
              p["reduction_coordinates"] == 11 and abs(p["critical_value"] - h["critical_value"]) <= 1e-12,
              f"{p['critical_value']} vs {h['critical_value']}")
        got, want = p["physical"]["cycle_half_peak_to_peak"], (c["physical"] or {}).get("half_peak_to_peak")
        if got is not None and "largest" in got:  # over 1000 DOFs: the 20 largest entries and max_abs
            got, want = got["largest"] | {"max": got["max_abs"]}, want["largest"] | {"max": want["max_abs"]}
        same = p["cycle"]["status"] == c["status"] and (got is None) == (want is None) and (
            got is None or (got.keys() == want.keys() and
                            max(abs(got[k] - want[k]) for k in got) <= 1e-9 * max(got.values())))
        check(f"fe brake: study's cycle at P = {p['value']} is limit-cycle --modes' in every full DOF", same,
              f"{p['cycle']['status']} vs {c['status']}")
    ok = [p for p in st["points"] if p["cycle"]["status"] == "converged"]
    check("fe brake: study found the cycle at 1.2 MPa", len(ok) == 1 and ok[0]["value"] == 1.2e6)


def generate(d, *args):
    """scripts/fe_brake.py --out d with `args`: its summary (JSON on stdout)."""
    return json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/fe_brake.py", "--out", d, *args], check=True,
                                     capture_output=True, text=True, timeout=600).stdout)


def interface_pairs(d):
    """scripts/contact_pairs.py on the generator's deck (its node sets of the interface) gives
    the generator's pairs, and their areas, normals and sliding directions are the geometry's:
    the pad's footprint of m trapezoidal cells, area (ro^2 - rp^2) m sin(2 pi / nt) / 2."""
    gen = generate(d, "--dofs", "1000")
    sys.path.insert(0, f"{SOURCE}/scripts")
    from fe_brake import GEOM
    tool = [PYTHON, f"{SOURCE}/scripts/contact_pairs.py", f"{d}/brake.inp", "--out", f"{d}/deck_pairs.csv"]
    subprocess.run([*tool, "--a", "PAD1_CONTACT", "--b", "DISC_FACE1"], check=True, capture_output=True, timeout=600)
    mine = np.loadtxt(f"{d}/deck_pairs.csv", delimiter=",", skiprows=1)
    theirs = np.loadtxt(f"{d}/contact_pairs.csv", delimiter=",", skiprows=1)
    check("contact pairs from the deck's node sets are the generator's",
          mine.shape == theirs.shape and (mine[:, :2] == theirs[:, :2]).all() and
          np.abs(mine[:, 2] / theirs[:, 2] - 1).max() <= 1e-10 and np.abs(mine[:, 3:] - theirs[:, 3:]).max() <= 1e-10)
    nt, m = gen["divisions"]["nt"], round(gen["pad_angle_deg"] * gen["divisions"]["nt"] / 360)
    exact = 0.5 * (GEOM["ro"] ** 2 - GEOM["rp"] ** 2) * m * math.sin(2 * math.pi / nt)
    check("contact pairs: the areas sum to the pad's footprint to 1e-12", abs(mine[:, 2].sum() / exact - 1) <= 1e-12,
          f"{mine[:, 2].sum()} vs {exact}")
    x = np.loadtxt(f"{d}/brake.inp", delimiter=",", skiprows=2, max_rows=gen["nodes"])[mine[:, 0].astype(int) - 1]
    radial = x[:, 1:3] / np.linalg.norm(x[:, 1:3], axis=1)[:, None]
    check("contact pairs: normals -z, sliding along e_theta", np.abs(mine[:, 3:6] - [0, 0, -1]).max() <= 1e-12 and
          np.abs(mine[:, 6:8] - np.c_[-radial[:, 1], radial[:, 0]]).max() <= 1e-9 and np.abs(mine[:, 8]).max() <= 1e-12)
    p = subprocess.run([*tool, "--a", "PAD1_CONTACT", "--b", "CLAMP"], capture_output=True, text=True, timeout=600)
    check("contact pairs: meshes that do not match are refused", p.returncode == 1 and "do not match" in p.stderr,
          p.stderr.strip())
    p = subprocess.run([*tool, "--a", "PAD1", "--b", "DISC_FACE1"], capture_output=True, text=True, timeout=600)
    check("contact pairs: an unknown node set is named", p.returncode == 1 and "no *NSET named PAD1" in p.stderr,
          p.stderr.strip())


def read_pairs(path):
    """(node_a, b nodes (pairs x K), weights (pairs x K), area, n, t) of a contact-pair CSV
    with one node of a per pair (K slots); a node-to-node pair is one node of weight 1."""
    a, _, b, w, area, n, t = contact_pairs.read_csv(path)
    return a[:, 0], b, w, area, n, t


def gaps(pairs, u):
    """g = n . (u_a - sum_i w_i u_bi) of every pair for nodal displacements u[node id - 1]
    (an unused slot, node 0, has weight 0)."""
    a, b, w, _, n, _ = pairs
    return np.einsum("pk,pk->p", n, u[a - 1] - np.einsum("pi,pik->pk", w, u[b - 1]))


def deck_xyz(d, nodes):
    return np.loadtxt(f"{d}/brake.inp", delimiter=",", skiprows=2, max_rows=nodes)[:, 1:]


def surface_pairs():
    """Node-to-surface pairs (scripts/contact_pairs.py --surface; fe_brake.py --pad-mesh-ratio)
    against references that do not use the projection: on the matching mesh they are the
    node-to-node pairs; on a non-matching one a rigid translation of the disc changes every
    gap by -n . d and a linear displacement field of the disc is interpolated exactly at the
    pad node's foot on the disc's face (the plane z = h), the areas sum to the pad's
    footprint; whirl's Hopf point on it is the scipy reference's, and is compared with the
    matching mesh's."""
    sys.path.insert(0, f"{SOURCE}/scripts")
    from fe_brake import GEOM
    rng = np.random.default_rng(7)
    with tempfile.TemporaryDirectory() as t:
        def brake(d, *extra):
            return generate(d, "--dofs", "1000", *extra)

        def tool(d, *extra, out="deck.csv"):
            return subprocess.run([PYTHON, f"{SOURCE}/scripts/contact_pairs.py", f"{d}/brake.inp", "--a",
                                   "PAD1_CONTACT", "--out", f"{d}/{out}", *extra], capture_output=True, text=True,
                                  timeout=600)
        # The projection on warped faces: p = x(xi0, eta0) + s n(xi0, eta0) has its foot at
        # (xi0, eta0), where p - x is normal to both tangents, by construction.
        from contact_pairs import project, shape
        worst = 0.0
        for _ in range(50):
            X = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) + 0.3 * rng.standard_normal((4, 3))
            xi0 = rng.uniform(-0.9, 0.9, 2)
            N, dNa, dNb = shape(4, *xi0)
            normal = np.cross(dNa @ X, dNb @ X)
            p = N @ X + 0.05 * rng.standard_normal() * normal / np.linalg.norm(normal)
            worst = max(worst, np.abs(project(X, p) - xi0).max())
        check("surface pairs: the Newton projection finds the foot on warped faces to 1e-12", worst <= 1e-12,
              f"worst {worst:.1e}")
        match, other = f"{t}/matching", f"{t}/nonmatching"
        gen = brake(match)
        for extra, out in (([], "node.csv"), (["--surface"], "surface.csv")):
            tool(match, "--b", "DISC_FACE1", *extra, out=out).check_returncode()
        node, surf = read_pairs(f"{match}/node.csv"), read_pairs(f"{match}/surface.csv")
        onehot = surf[1] == node[1][:, :1]
        check("surface pairs, matching mesh: weight 1 on the coincident node, 0 elsewhere",
              (surf[0] == node[0]).all() and (onehot.sum(axis=1) == 1).all() and
              np.abs(surf[2] - onehot).max() <= 1e-12)
        u = rng.standard_normal((gen["nodes"], 3))
        check("surface pairs, matching mesh: the gaps, areas, normals and sliding directions of node-to-node to 1e-12",
              np.abs(gaps(surf, u) - gaps(node, u)).max() <= 1e-12 * np.abs(u).max() and
              np.abs(surf[3] / node[3] - 1).max() <= 1e-12 and np.abs(surf[4] - node[4]).max() <= 1e-12 and
              np.abs(surf[5] - node[5]).max() <= 1e-12)

        nm = brake(other, "--pad-mesh-ratio", "1.5")
        p = tool(other, "--b", "DISC_FACE1")
        check("non-matching mesh: node-to-node pairing refuses it", p.returncode == 1 and "do not match" in p.stderr,
              p.stderr.strip())
        tool(other, "--b", "DISC_FACE1", "--surface").check_returncode()
        pairs = read_pairs(f"{other}/deck.csv")
        a, b, w, area, n, tang = pairs
        gen_pairs = read_pairs(f"{other}/contact_pairs.csv")  # the generator's, from its unrounded coordinates
        u = rng.standard_normal((nm["nodes"], 3))  # a node on a face's edge may take either face
        check("non-matching mesh: the generator's pairs are those from the deck (gaps of a random field)",
              (pairs[0] == gen_pairs[0]).all() and np.abs(gaps(pairs, u) - gaps(gen_pairs, u)).max() <= 1e-9 and
              max(np.abs(x - y).max() for x, y in zip(pairs[3:], gen_pairs[3:])) <= 1e-9)
        check("non-matching mesh: weights in [0, 1], summing to 1", w.min() >= 0 and w.max() <= 1 and
              np.abs(w.sum(axis=1) - 1).max() <= 1e-14)
        xyz = deck_xyz(other, nm["nodes"])
        disc = np.unique(b[w > 0])
        d = rng.standard_normal(3)
        u = np.zeros((nm["nodes"], 3))
        u[disc - 1] = d
        check("non-matching mesh: a rigid translation d of the disc changes every gap by -n . d to 1e-12",
              np.abs(gaps(pairs, u) + n @ d).max() <= 1e-12 * np.linalg.norm(d))
        # u = A x + c on the disc, interpolated at the foot (x_a, y_a, h) of each pad node; the
        # nodes on the outer rim between two disc nodes lie outside the disc's chord of the rim
        # (by at most its sagitta ro (1 - cos(pi / nt))) and are moved onto it.
        A, c = rng.standard_normal((3, 3)), rng.standard_normal(3)
        u[:] = xyz @ A.T + c
        foot = np.c_[xyz[a - 1, :2], np.full(len(a), GEOM["h"])]
        err = np.linalg.norm(np.einsum("pi,pik->pk", w, u[b - 1]) - (foot @ A.T + c), axis=1) / np.linalg.norm(A, 2)
        nt = nm["divisions"]["nt"]
        r, th = np.hypot(*xyz[a - 1, :2].T), np.arctan2(xyz[a - 1, 1], xyz[a - 1, 0]) * nt / (2 * np.pi)
        rim = (np.abs(r - GEOM["ro"]) < 1e-9) & (np.abs(th - np.round(th)) > 1e-6)
        check("non-matching mesh: a linear field of the disc is interpolated exactly at the feet inside its faces",
              rim.sum() > 0 and (~rim).sum() > rim.sum() and err[~rim].max() <= 1e-12 * GEOM["ro"] and
              err[rim].max() <= GEOM["ro"] * (1 - math.cos(math.pi / nt)), f"{(~rim).sum()} inside, {rim.sum()} on the rim")
        p = tool(other, "--b", "DISC_FACE1", "--surface", "--outside", "1e-6")
        listed = sorted(int(x.split()[0]) for x in p.stderr.split(": ")[-1].split(", "))
        check("non-matching mesh: --outside 1e-6 refuses the rim nodes, listing every one",
              p.returncode == 1 and listed == sorted(a[rim]), p.stderr.strip())
        p = tool(other, "--b", "CLAMP", "--surface")
        check("non-matching mesh: nodes that project onto no face are an error listing them",
              p.returncode == 1 and f"{len(a)} node(s) of body a lie on no face" in p.stderr, p.stderr[:200])
        pad_nt = nm["divisions"]["pad_nt"]
        m = round(nm["pad_angle_deg"] * nt / 360)
        exact = 0.5 * (GEOM["ro"] ** 2 - GEOM["rp"] ** 2) * pad_nt * math.sin(2 * math.pi * m / nt / pad_nt)
        radial = xyz[a - 1, :2] / r[:, None]
        check("non-matching mesh: areas sum to the pad's footprint to 1e-12, normals -z, sliding e_theta",
              abs(area.sum() / exact - 1) <= 1e-12 and np.abs(n - [0, 0, -1]).max() <= 1e-12 and
              np.abs(tang[:, :2] - np.c_[-radial[:, 1], radial[:, 0]]).max() <= 1e-9, f"{area.sum()} vs {exact}")

        # End to end. On the 1.5 pad (3 x 6 cells for the disc's 2 x 4 under it) against the scipy
        # reference, which reads the same CSV. For the comparison with the matching mesh's mu0 the
        # 1.25 pad (2 x 5: the same radial cells, non-matching in angle), the least change of the
        # pad's own discretisation: mu0 falls as the pad is refined (docs/fe-models.md, "The FE
        # brake generator"), so the 1.5 pad's is reported, not bounded.
        near = f"{t}/near"
        brake(near, "--pad-mesh-ratio", "1.25")
        h = [json.loads(run("hopf", "-m", f"{x}/model.toml", "--json", "-q", "--band-max-hz", "8000").stdout)
             for x in (match, near, other)]
        ref = json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", other, "--json"],
                                        check=True, capture_output=True, text=True, timeout=900).stdout)
        check("non-matching brake: hopf on the sparse path, mu0 the scipy reference's to 1e-6",
              h[2]["linear_solver"] == "sparse" and h[2]["dofs"] == nm["dofs"] and h[2]["status"] == "converged" and
              abs(h[2]["critical_value"] - ref["mu0"]) <= 1e-6, f"{h[2]['critical_value']} vs {ref['mu0']}")
        mu, f = [x["critical_value"] for x in h], [x["frequency_hz"] for x in h]
        for k, name in ((1, "1.25"), (2, "1.5")):
            print(f"     pad mesh ratio {name} ({h[k]['dofs']} DOFs): mu0 {mu[k]:.6f} at {f[k]:.2f} Hz; matching mesh "
                  f"({h[0]['dofs']} DOFs): mu0 {mu[0]:.6f} at {f[0]:.2f} Hz ({mu[k] / mu[0] - 1:+.2%}, "
                  f"{f[k] / f[0] - 1:+.2%})")
            check(f"non-matching brake ({name}): the matching mesh's mode, frequency within 1 %",
                  h[k]["status"] == "converged" and abs(f[k] / f[0] - 1) <= 0.01)
        check("non-matching brake (1.25): mu0 within 5 % of the matching mesh's", abs(mu[1] / mu[0] - 1) <= 0.05)


def fe_brake():
    with tempfile.TemporaryDirectory() as d:
        interface_pairs(d)  # builds the brake
        # The reference's band (fe_brake_reference.py: 500-8000 Hz; no mode below 500 Hz).
        h = json.loads(run("hopf", "-m", f"{d}/model.toml", "--json", "-q", "--band-max-hz", "8000").stdout)
        ref = json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", d, "--json"],
                                        check=True, capture_output=True, text=True, timeout=900).stdout)
        check("fe brake: linear_solver sparse", h["linear_solver"] == "sparse" and h["dofs"] == ref["dofs"])
        study_of_reductions(d, ref)
        band_eigenvalues(d)
        branch_of_reduction(d)
        sweep_and_map(d, h["critical_value"])
        # Below mu0 the search finds no crossing, and says on which side of the axis the band stays.
        below = run("hopf", "-m", f"{d}/model.toml", "-q", "--band-max-hz", "8000", "--to", "0.3", expect=3).stderr
        check("fe brake: no crossing below mu0, and the band stays stable", "stays negative" in below, below.strip())
        check("fe brake: mu0 agrees with the scipy reference to 1e-6",
              abs(h["critical_value"] - ref["mu0"]) <= 1e-6, f"{h['critical_value']} vs {ref['mu0']}")
        # Newton's method from the reduction's prediction, its slope from the left eigenvector;
        # the transversality against the central difference of the band's eigenvalues. Their
        # real parts are good to about 1e-7 1/s (Ritz values of one real shift 30,000 rad/s
        # away: 1e-7 of 260 1/s per unit mu over 2e-4 would be 2e-6), hence 1e-3.
        d_mu = 1e-3
        sigma = []
        for mu in (h["critical_value"] - d_mu, h["critical_value"] + d_mu):
            modes = json.loads(run("eigen", "-m", f"{d}/model.toml", "--json", "-q", "--band-max-hz", "8000",
                                   "-s", f"mu={mu!r}").stdout)["modes"]
            sigma.append(min(modes, key=lambda m: abs(m["imag_rad_s"] - h["omega_rad_s"]))["real_part"])
        slope = (sigma[1] - sigma[0]) / (2 * d_mu)
        check("fe brake: the Hopf point by Newton's method, its transversality the band's difference to 1e-6",
              h["refinement"] == "Newton" and abs(h["transversality"] / slope - 1) <= 1e-6,
              f"{h['refinement']}: {h['transversality']} vs {slope}")
        # Newton's fallback, the bracket about the reduction's prediction and Brent's method:
        # the same crossing (each stops within 1e-12 |lambda| of Re lambda = 0, 1.2e-10 in mu).
        b = json.loads(run("hopf", "-m", f"{d}/model.toml", "--json", "-q", "--band-max-hz", "8000",
                           "--refinement", "brent").stdout)
        check("fe brake: the bracket and Brent's method give Newton's mu0 to 1e-9, its transversality to 1e-6",
              b["refinement"] == "Brent" and abs(b["critical_value"] - h["critical_value"]) <= 1e-9
              and abs(b["transversality"] / h["transversality"] - 1) <= 1e-6,
              f"{b['refinement']}: {b['critical_value']!r} vs {h['critical_value']!r}, "
              f"{b['transversality']} vs {h['transversality']}")
        # The reference reports the frequency at mu0 + 1e-3 (on the unstable side): 2e-6 away.
        check("fe brake: frequency agrees with the scipy reference to 1e-5",
              abs(h["frequency_hz"] - ref["frequency_hz"]) <= 1e-5 * ref["frequency_hz"],
              f"{h['frequency_hz']} vs {ref['frequency_hz']}")
    free_disc_frequencies("free disc")


def free_disc_frequencies(label, *extra):
    """The free disc's eigenfrequencies from whirl's reading of CalculiX's matrices against
    CalculiX's own *FREQUENCY step on the same mesh (fe_brake.py --free-disc, `extra`)."""
    with tempfile.TemporaryDirectory() as d:
        generate(d, "--dofs", "1000", "--free-disc", *extra)
        with open(f"{d}/model.toml", "w") as f:
            f.write('[parameters]\n[matrices]\nformat = "calculix"\ndofs = "brake.dof"\nmass = "brake.mas"\n'
                    'stiffness = "brake.sti"\n')
        with open(f"{d}/free_disc_frequencies.json") as f:
            ccx_hz = json.load(f)["frequencies_hz"]
        top = max(ccx_hz)
        modes = json.loads(run("eigen", "-m", f"{d}/model.toml", "--json", "-q", "--band-max-hz",
                               str(1.05 * top)).stdout)["modes"]
        got = sorted(m["frequency_hz"] for m in modes)
        worst = max(min(abs(g - f) for g in got) / f for f in ccx_hz)
        # CalculiX prints 7 significant digits: 2e-6 is its rounding, not whirl's error.
        check(f"{label}: every CalculiX frequency is one of whirl's to 2e-6", len(ccx_hz) >= 10 and worst <= 2e-6,
              f"{len(ccx_hz)} frequencies, worst {worst:.2e}")

# Reference elements in the node order of Abaqus and CalculiX: corners, then a mid-side
# node at the midpoint of each edge, in the manuals' order of the edges.
REFERENCE_SOLIDS = {
    "C3D4": ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], []),
    "C3D10": ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], [(1, 2), (2, 3), (3, 1), (1, 4), (2, 4), (3, 4)]),
    "C3D6": ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1)], []),
    "C3D15": ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1)],
              [(1, 2), (2, 3), (3, 1), (4, 5), (5, 6), (6, 4), (1, 4), (2, 5), (3, 6)]),
    "C3D8": ([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)], []),
    "C3D20": ([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
              [(1, 2), (2, 3), (3, 4), (4, 1), (5, 6), (6, 7), (7, 8), (8, 5), (1, 5), (2, 6), (3, 7), (4, 8)]),
}


def solid_faces_and_shapes(t, rng):
    """contact_pairs.py's solids and faces: a deck of one element of each type, read back
    (a C3D20's record continues on a second line), has its faces' mid-side nodes at the
    midpoints of consecutive corners, outward normals, and nodal areas that sum to the
    element's surface area (1/3 each on a linear triangle; 1/19 and 16/57 of a flat 6-node
    triangle's area at its corners and mid-sides); the Newton projection finds the foot on
    warped faces of 3, 6 and 8 nodes."""
    from contact_pairs import faces_on, nodal_areas, project, read_inp, shape
    deck, first = [], 1
    for kind, (corners, edges) in REFERENCE_SOLIDS.items():
        X = np.array(corners, float)
        X = np.r_[X, np.reshape([(X[i - 1] + X[j - 1]) / 2 for i, j in edges], (-1, 3))] + [3.0 * first, 0, 0]
        nodes = list(range(first, first + len(X)))
        deck.append((kind, X, nodes))
        first += len(X)
    with open(f"{t}/solids.inp", "w") as f:
        f.write("*NODE\n" + "".join(f"{n}," + ",".join(map(repr, x)) + "\n" for _, X, ns in deck for n, x in zip(ns, X)))
        for k, (kind, _, ns) in enumerate(deck):
            record = [k + 1, *ns]
            f.write(f"*ELEMENT, TYPE={kind}\n" + ",\n".join(",".join(map(str, record[i:i + 16]))
                                                           for i in range(0, len(record), 16)) + "\n")
    xyz, _, solids = read_inp(f"{t}/solids.inp")
    tet, wedge = 1.5 + math.sqrt(3) / 2, 3 + math.sqrt(2)   # the reference elements' surface areas
    surface = {"C3D4": tet, "C3D10": tet, "C3D6": wedge, "C3D15": wedge, "C3D8": 6.0, "C3D20": 6.0}
    for (kind, X, ns), e in zip(deck, solids):
        faces = faces_on(xyz, [e], ns)
        ok = tuple(ns) == e and len(faces) == {4: 4, 6: 5, 8: 6}[len(REFERENCE_SOLIDS[kind][0])]
        for q, v in faces:
            P = xyz[np.array(q) - 1]
            k = {3: 3, 4: 4, 6: 3, 8: 4}[len(q)]
            ok &= len(q) in (k, 2 * k) and v @ (P.mean(axis=0) - X.mean(axis=0)) > 0
            if len(q) == 2 * k:
                ok &= np.abs(P[k:] - (P[:k] + np.roll(P[:k], -1, axis=0)) / 2).max() <= 1e-15
        total = sum(nodal_areas(xyz, [q for q, _ in faces]).values())
        ok &= abs(total - surface[kind]) <= 1e-12
        check(f"contact_pairs.py: the faces of a {kind}, their mid-sides, normals and areas", ok, f"area {total}")
    for record, message in (("1,1,2,3,7", "bad.inp:7: the element names node 7, which no *NODE line defines"),
                            ("1,1,2,3,", "bad.inp:7: the element 1 has 3 of its 4 nodes")):
        with open(f"{t}/bad.inp", "w") as f:
            f.write(f"*NODE\n1,0,0,0\n2,1,0,0\n3,0,1,0\n4,0,0,1\n*ELEMENT, TYPE=C3D4\n{record}\n*NSET, NSET=A\n1,2,3\n")
        p = subprocess.run([PYTHON, f"{SOURCE}/scripts/contact_pairs.py", f"{t}/bad.inp", "--a", "A", "--b", "A",
                            "--out", f"{t}/bad.csv"], capture_output=True, text=True, timeout=60)
        check(f"contact_pairs.py: a bad element record is an error naming it ({record})",
              p.returncode == 1 and message in p.stderr and "Traceback" not in p.stderr, p.stderr.strip())
    T6 = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [1, 0, 0], [1, 0.5, 0], [0, 0.5, 0]])
    lumped = nodal_areas(T6, [tuple(range(1, 7))])
    check("contact_pairs.py: a flat 6-node triangle's areas are 1/19 and 16/57 of it, a 3-node one's 1/3",
          max(abs(lumped[i] - (1 / 19 if i <= 3 else 16 / 57)) for i in lumped) <= 1e-14 and
          max(abs(a - 1 / 3) for a in nodal_areas(T6, [(1, 2, 3)]).values()) <= 1e-15)
    worst = {}
    for k in (3, 6, 8):
        for _ in range(50):
            C = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]] if k in (3, 6) else [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
            X = np.r_[C, (C + np.roll(C, -1, axis=0)) / 2] if k in (6, 8) else C
            X = X + 0.05 * rng.standard_normal(X.shape)   # warped, gently enough that the foot is unique
            xi0 = rng.uniform(0.05, 0.45, 2) if k in (3, 6) else rng.uniform(-0.9, 0.9, 2)
            N, dNa, dNb = shape(k, *xi0)
            normal = np.cross(dNa @ X, dNb @ X)
            p = N @ X + 0.02 * rng.standard_normal() * normal / np.linalg.norm(normal)
            worst[k] = max(worst.get(k, 0.0), np.abs(project(X, p) - xi0).max())
            # the same face of a fine mesh, 1 mm across and 0.18 m from the origin (the round-off
            # of the uncentred residual left 42 of these 150 projections unconverged)
            xi = project(1e-3 * X + [0.15, 0.1, 0.02], 1e-3 * p + [0.15, 0.1, 0.02])
            worst[k] = max(worst[k], np.abs(xi - xi0).max() if xi is not None else math.inf)
    check("contact_pairs.py: the projection finds the foot on warped faces of 3, 6 and 8 nodes to 1e-12, "
          "of unit size at the origin and of 1 mm far from it", max(worst.values()) <= 1e-12, str(worst))


def deck_pairs(d, *extra):
    """scripts/contact_pairs.py on the generator's deck in d, its interface's node sets: the CSV's path."""
    subprocess.run([PYTHON, f"{SOURCE}/scripts/contact_pairs.py", f"{d}/brake.inp", "--a", "PAD1_CONTACT", "--b",
                    "DISC_FACE1", "--out", f"{d}/deck.csv", *extra], check=True, capture_output=True, timeout=600)
    return f"{d}/deck.csv"


def band_hopf(d, band=True):
    """whirl hopf on the brake in d, in the band 0-8000 Hz (else the first crossing over all
    frequencies): its JSON."""
    return json.loads(run("hopf", "-m", f"{d}/model.toml", "--json", "-q", *(("--band-max-hz", "8000") if band else ())).stdout)


def quadratic():
    """The brake of 20-node hexahedra (fe_brake.py --order 2, CalculiX C3D20), whose contact
    faces have 8 nodes: the deck's pairs are the generator's; on the matching mesh the
    node-to-surface pairs are the node-to-node ones (a serendipity face's shape functions
    are 1 at their node, 0 at the others); on a non-matching pad the weights (some negative)
    interpolate a linear field of the disc exactly at every foot inside the disc's faces;
    the HRZ areas are positive and sum to the pad's footprint; whirl's Hopf point reads the
    8-slot CSV as the scipy reference does; the free C3D20 disc's frequencies from whirl's
    reading of the matrices are CalculiX's own; and the band's crossing, which moves by 18 % from
    1077 to 9449 DOFs with C3D8 (bending locks them), moves by less than 1 % from the
    smallest C3D20 mesh to the next."""
    sys.path.insert(0, f"{SOURCE}/scripts")
    from fe_brake import GEOM
    rng = np.random.default_rng(11)
    with tempfile.TemporaryDirectory() as t:
        def brake(d, *extra):
            return generate(d, "--order", "2", *extra)

        def tool(d, *extra):
            return read_pairs(deck_pairs(d, *extra))

        solid_faces_and_shapes(t, rng)
        free_disc_frequencies("C3D20 free disc", "--order", "2")
        match, other, finer = f"{t}/matching", f"{t}/nonmatching", f"{t}/finer"
        gen = brake(match, "--dofs", "1000")
        xyz = deck_xyz(match, gen["nodes"])
        u = rng.standard_normal((gen["nodes"], 3))
        node, surf, mine = tool(match), tool(match, "--surface"), read_pairs(f"{match}/contact_pairs.csv")
        nt, m, nr = gen["divisions"]["nt"], round(gen["pad_angle_deg"] * gen["divisions"]["nt"] / 360), gen["divisions"]["nr2"]
        corners_and_mid_sides = (nr + 1) * (m + 1) + nr * (m + 1) + (nr + 1) * m
        check("C3D20: the deck's node-to-node pairs are the generator's, one per corner and mid-side node of the face",
              (node[0] == mine[0]).all() and (node[1] == mine[1]).all() and
              np.abs(gaps(node, u) - gaps(mine, u)).max() <= 1e-12 and len(node[0]) == corners_and_mid_sides,
              f"{len(node[0])} pairs")
        exact = 0.5 * (GEOM["ro"] ** 2 - GEOM["rp"] ** 2) * m * math.sin(2 * math.pi / nt)
        check("C3D20: areas positive, summing to the pad's footprint to 1e-12",
              node[3].min() > 0 and abs(node[3].sum() / exact - 1) <= 1e-12, f"{node[3].sum()} vs {exact}")
        onehot = surf[1] == node[1][:, :1]
        check("C3D20, matching mesh: surface pairs of 8-node faces put weight 1 on the coincident node",
              surf[1].shape[1] == 8 and (onehot.sum(axis=1) == 1).all() and np.abs(surf[2] - onehot).max() <= 1e-12 and
              np.abs(gaps(surf, u) - gaps(node, u)).max() <= 1e-12 * np.abs(u).max())

        nm = brake(other, "--dofs", "1000", "--pad-mesh-ratio", "1.5")
        pairs, xyz = tool(other, "--surface"), deck_xyz(other, nm["nodes"])
        a, b, w, area = pairs[:4]
        check("C3D20, non-matching mesh: weights in [-1/4, 1], some negative, summing to 1",
              w.min() >= -0.25 and w.min() < -1e-3 and w.max() <= 1 and np.abs(w.sum(axis=1) - 1).max() <= 1e-13)
        A, c = rng.standard_normal((3, 3)), rng.standard_normal(3)
        field = xyz @ A.T + c
        err = np.linalg.norm(np.einsum("pi,pik->pk", w, field[b - 1]) - (xyz[a - 1] @ A.T + c), axis=1)
        # the disc's faces are flat (z = h), so every pad node inside the disc's polygon lies on
        # one: those within its inscribed circle r <= ro cos(pi / nt) at least
        inside = np.hypot(*xyz[a - 1, :2].T) <= GEOM["ro"] * math.cos(math.pi / nt) - 1e-9
        check("C3D20, non-matching mesh: a linear field of the disc is interpolated exactly at the feet",
              inside.sum() > len(a) / 2 and err[inside].max() <= 1e-12 * np.linalg.norm(A, 2) * GEOM["ro"],
              f"{inside.sum()} of {len(a)} nodes inside, worst {err[inside].max():.1e}")
        pad_nt = nm["divisions"]["pad_nt"]
        exact = 0.5 * (GEOM["ro"] ** 2 - GEOM["rp"] ** 2) * pad_nt * math.sin(2 * math.pi * m / nt / pad_nt)
        check("C3D20, non-matching mesh: areas positive, summing to the pad's footprint to 1e-12",
              area.min() > 0 and abs(area.sum() / exact - 1) <= 1e-12)

        h = band_hopf(other)
        ref = json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", other, "--json"],
                                        check=True, capture_output=True, text=True, timeout=900).stdout)
        check("C3D20, non-matching brake (8-slot pairs): mu0 the scipy reference's to 1e-6",
              h["status"] == "converged" and h["dofs"] == nm["dofs"] and abs(h["critical_value"] - ref["mu0"]) <= 1e-6,
              f"{h['critical_value']} vs {ref['mu0']}")
        eq = json.loads(run("equilibrium", "-m", f"{match}/model.toml", "--json", "-q").stdout)
        check("C3D20: the equilibrium converges in Newton's few steps, at the residual's round-off (18 iterations "
              "before, stalled at it)", eq["status"] == "converged" and eq["iterations"] <= 8,
              f"{eq['iterations']} iterations, |R| = {eq['residual_norm']:.2e} N")
        fine = brake(finer, "--dofs", "3000")
        h1, h2 = band_hopf(match), band_hopf(finer)
        mu1, mu2 = h1["critical_value"], h2["critical_value"]
        print(f"     C3D20: mu0 {mu1:.6f} at {h1['frequency_hz']:.2f} Hz on {gen['dofs']} DOFs, {mu2:.6f} at "
              f"{h2['frequency_hz']:.2f} Hz on {fine['dofs']} DOFs")
        check("C3D20: the band's crossing moves by less than 1 % from the smallest mesh to the next, its frequency by 5 %",
              h1["status"] == h2["status"] == "converged" and abs(mu1 / mu2 - 1) <= 0.01 and
              abs(h1["frequency_hz"] / h2["frequency_hz"] - 1) <= 0.05)


def segment():
    """Surface-to-surface pairs (contact_pairs.py --segment, fe_brake.py --segment) on the brake
    of 20-node hexahedra: one per 2 x 2 Gauss point of the pad's faces, the deck's are the
    generator's, both sides' weights give the same point (the meshes match), the areas sum to
    the footprint; the static contact stress is positive everywhere, where nodal pairs on the
    same mesh pull at the corners; whirl's Hopf point reads the two-sided CSV as the scipy
    reference does; and the first crossing over all frequencies, which nodal pairs put at
    mu 0.09 on 3913 DOFs and 0.14 on 9589, converges with them (docs/fe-convergence.md)."""
    from fe_brake import GEOM
    with tempfile.TemporaryDirectory() as t:
        match, nodal, fine, finer = f"{t}/segment", f"{t}/nodal", f"{t}/fine", f"{t}/finer"
        gen = generate(match, "--order", "2", "--dofs", "1000", "--segment")
        generate(nodal, "--order", "2", "--dofs", "1000")
        an, aw, bn, bw, area, n, _ = deck = contact_pairs.read_csv(deck_pairs(match, "--segment"))
        mine = contact_pairs.read_csv(f"{match}/contact_pairs.csv")
        xyz = deck_xyz(match, gen["nodes"])
        nt, m, nr = gen["divisions"]["nt"], round(gen["pad_angle_deg"] * gen["divisions"]["nt"] / 360), gen["divisions"]["nr2"]
        check("segment pairs: the deck's are the generator's, 4 per 8-node face of the pad",
              all((x == y).all() for x, y in zip(deck[:4:2], mine[:4:2])) and
              all(np.abs(x - y).max() <= 1e-12 for x, y in zip(deck[1::2], mine[1::2])) and
              an.shape == (4 * nr * m, 8) and bn.shape[1] == 8, f"{len(an)} pairs")
        pa, pb = np.einsum("pj,pjk->pk", aw, xyz[an - 1]), np.einsum("pi,pik->pk", bw, xyz[bn - 1])
        exact = 0.5 * (GEOM["ro"] ** 2 - GEOM["rp"] ** 2) * m * math.sin(2 * math.pi / nt)
        check("segment pairs: both sides' weights (sum 1, some negative) give the same point, the areas sum to "
              "the footprint to 1e-12",
              np.abs(pa - pb).max() <= 1e-12 * GEOM["ro"] and aw.min() < 0 and
              np.abs(aw.sum(axis=1) - 1).max() <= 1e-13 and abs(area.sum() / exact - 1) <= 1e-12 and
              np.abs(n[:, 2] + 1).max() <= 1e-12, f"worst {np.abs(pa - pb).max():.1e} m")
        eq_s, eq_n = (json.loads(run("equilibrium", "-m", f"{d}/model.toml", "--json", "-q").stdout) for d in (match, nodal))
        check("segment pairs: the static contact stress is positive at every point (nodal pairs pull at the corners)",
              eq_s["status"] == "converged" and eq_s["min_contact_stress_pa"] > 0.3e6 and
              eq_n["min_contact_stress_pa"] < 0, f"{eq_s['min_contact_stress_pa']:.4g} Pa, nodal "
              f"{eq_n['min_contact_stress_pa']:.4g} Pa (pressure 1 MPa)")
        h = band_hopf(match)
        ref = json.loads(subprocess.run([PYTHON, f"{SOURCE}/scripts/reference/fe_brake_reference.py", match, "--json"],
                                        check=True, capture_output=True, text=True, timeout=900).stdout)
        check("segment pairs: mu0 the scipy reference's to 1e-6", h["status"] == "converged" and
              abs(h["critical_value"] - ref["mu0"]) <= 1e-6, f"{h['critical_value']} vs {ref['mu0']}")
        generate(fine, "--order", "2", "--dofs", "3000", "--segment")
        generate(finer, "--order", "2", "--dofs", "10000", "--segment")
        first = [band_hopf(d, band=False) for d in (fine, finer)]
        mu, hz = [f["critical_value"] for f in first], [f["frequency_hz"] for f in first]
        print(f"     segment pairs, first crossing over all frequencies: mu0 {mu[0]:.6f} at {hz[0]:.1f} Hz (3913 DOFs), "
              f"{mu[1]:.6f} at {hz[1]:.1f} Hz (9589 DOFs)")
        check("segment pairs: the first crossing over all frequencies moves by less than 2 % from 3913 to 9589 DOFs",
              all(f["status"] == "converged" for f in first) and abs(mu[0] / mu[1] - 1) <= 0.02 and
              abs(hz[0] / hz[1] - 1) <= 0.02 and min(mu) > 0.25)


{"matrix_market": matrix_market, "fe_brake": fe_brake, "surface_pairs": surface_pairs, "quadratic": quadratic,
 "segment": segment}[CHECK]()
if failures:
    raise SystemExit(f"{len(failures)} check(s) failed: {failures}")
