#!/usr/bin/python3
"""Independent numpy/scipy reference for the FE brake written by scripts/fe_brake.py.

    /usr/bin/python3 scripts/reference/fe_brake_reference.py DIR --json
    /usr/bin/python3 scripts/reference/fe_brake_reference.py DIR --free-disc   # eigsh vs CalculiX

Reads DIR/model.toml (tomllib), brake.sti/.mas/.dof (CalculiX MATRIXSTORAGE: upper
triangle "row col value", 1-based, fixed DOFs removed), load.mtx and
contact_pairs.csv, and uses scipy.sparse only (no whirl code).

Model (SI units): M q'' + C q' + K q = P f + F_c(q; mu),  C = alpha M + beta K.
Per contact pair (a pad node, b disc node): g = n . (u_a - u_b),
N(g) = K1 g + K2 g^2 + K3 g^3 (Pa); force area N(g) (-n + mu t) on a and the
opposite on b.  A node-to-surface pair (--pad-mesh-ratio) has disc nodes b_i with
weights w_i instead of b: g = n . (u_a - sum w_i u_bi), force -w_i times a's on b_i.  With D (pairs x dofs, g = D q) and V (dofs x pairs, column p =
(-n + mu t) on a, (n - mu t) on b): F_c = V (area N(D q)), dF_c/dq = V diag(area N') D.

1. equilibrium: Newton on K q - P f - F_c(q) = 0 from q = 0 (splu of the
   non-symmetric tangent K_t = K - V diag(area N') D);
2. eigenvalues of (s^2 M + s C + K_t) x = 0 by scipy eigs on the first-order pencil
   A = [[0, I], [-K_t, -C]], B = diag(I, M), shift-invert with a LinearOperator that
   applies (A - sigma B)^-1 B using one complex LU of sigma^2 M + sigma C + K_t,
   sigma = 2 pi i f for shifts f across [--fmin, --fmax];
3. Hopf point: max Re(s) over the band, scanned over mu in [0, 1], refined by brentq;
   or (--eigen-at MU) only the band's eigenvalues at one mu.
"""
import argparse
import json
import math
import os
import sys
import time
import tomllib

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.optimize import brentq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import contact_pairs  # noqa: E402  (scripts/contact_pairs.py: the CSV of any header)


def read_sym(path, n):
    a = np.loadtxt(path)
    i, j, v = a[:, 0].astype(int) - 1, a[:, 1].astype(int) - 1, a[:, 2]
    off = i != j
    return sp.csc_matrix((np.concatenate([v, v[off]]), (np.concatenate([i, j[off]]), np.concatenate([j, i[off]]))),
                         shape=(n, n))


def read_dofs(path):
    with open(path) as f:
        return [tuple(int(x) for x in line.split(".")) for line in f if line.strip()]


def read_mtx_vector(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("%")]
    n = int(lines[0].split()[0])
    return np.array([float(l) for l in lines[1:n + 1]])


class Brake:
    def __init__(self, d):
        with open(os.path.join(d, "model.toml"), "rb") as f:
            self.model = tomllib.load(f)
        par = {k: v["value"] for k, v in self.model["parameters"].items()}
        self.par = par
        mat = self.model["matrices"]
        dofs = read_dofs(os.path.join(d, mat["dofs"]))
        n = self.n = len(dofs)
        self.K = read_sym(os.path.join(d, mat["stiffness"]), n)
        self.M = read_sym(os.path.join(d, mat["mass"]), n)
        self.f = read_mtx_vector(os.path.join(d, mat["load"])) * 1.0   # N/Pa
        row = {k: i for i, k in enumerate(dofs)}
        cp = self.model["contact_pairs"][0]
        # every header: a's nodes and weights, b's, area, n, t (contact_pairs.read_csv)
        an, aw, bn, bw, self.area, nv, tv = contact_pairs.read_csv(os.path.join(d, cp["file"]))
        self.npairs = len(self.area)
        Di, Dj, Dv, Ti, Tj, Tv = ([] for _ in range(6))
        for p in range(self.npairs):
            for k in range(3):
                for node, sgn in (*zip(an[p], aw[p]), *zip(bn[p], -bw[p])):
                    r = row.get((int(node), k + 1))
                    if r is None or sgn == 0:
                        continue          # fixed DOF (no displacement, force to the support) or unused slot
                    if nv[p, k]:
                        Di.append(p); Dj.append(r); Dv.append(sgn * nv[p, k])
                    if tv[p, k]:
                        Ti.append(r); Tj.append(p); Tv.append(sgn * tv[p, k])
        self.D = sp.csr_matrix((Dv, (Di, Dj)), shape=(self.npairs, n))
        self.Vn = -self.D.T.tocsr()                                    # (-n on a, n on b)
        self.Vt = sp.csr_matrix((Tv, (Ti, Tj)), shape=(n, self.npairs))  # (t on a, -t on b)
        self.law = [par[k] for k in cp["law"]]

    def N(self, g):
        K1, K2, K3 = self.law
        return K1 * g + K2 * g ** 2 + K3 * g ** 3

    def dN(self, g):
        K1, K2, K3 = self.law
        return K1 + 2 * K2 * g + 3 * K3 * g ** 2

    def V(self, mu):
        return (self.Vn + mu * self.Vt).tocsr()

    def tangent(self, q, mu):
        g = self.D @ q
        return (self.K - self.V(mu) @ sp.diags(self.area * self.dN(g)) @ self.D).tocsc()

    def equilibrium(self, mu, P=None, tol=1e-10, maxit=50):
        P = self.par["P"] if P is None else P
        q = np.zeros(self.n)
        V = self.V(mu)
        fP = P * self.f
        scale = np.linalg.norm(fP)
        for it in range(maxit):
            r = self.K @ q - fP - V @ (self.area * self.N(self.D @ q))
            if np.linalg.norm(r) < tol * scale:
                return q, it
            dq = sla.splu(self.tangent(q, mu)).solve(-r)
            # backtracking on the residual norm
            t = 1.0
            while t > 1e-4:
                qn = q + t * dq
                rn = self.K @ qn - fP - V @ (self.area * self.N(self.D @ qn))
                if np.linalg.norm(rn) < np.linalg.norm(r):
                    break
                t *= 0.5
            q = qn
        raise RuntimeError(f"Newton did not converge at mu={mu}")

    def eigen(self, mu, shifts_hz, k=12, q=None):
        if q is None:
            q, _ = self.equilibrium(mu)
        Kt = self.tangent(q, mu)
        a, b = self.par.get("alpha", 0.0), self.par.get("beta", 0.0)
        C = (a * self.M + b * self.K).tocsc()
        M, n = self.M, self.n
        out = []
        for f in shifts_hz:
            s = 2j * math.pi * f
            lu = sla.splu((s * s * M + s * C + Kt).tocsc().astype(complex))

            def op(x, s=s, lu=lu):
                # (A - s B)^-1 B x,  A = [[0, I], [-Kt, -C]], B = diag(I, M)
                b1, b2 = x[:n], M @ x[n:]
                y1 = lu.solve(-b2 - (C @ b1 + s * (M @ b1)))
                return np.concatenate([y1, b1 + s * y1])

            L = sla.LinearOperator((2 * n, 2 * n), matvec=op, dtype=complex)
            nu = sla.eigs(L, k=k, which="LM", return_eigenvectors=False, tol=1e-10)
            out.append(s + 1.0 / nu)
        lam = np.concatenate(out)
        lam = lam[lam.imag > 0]
        # de-duplicate (neighbouring shifts find the same eigenvalues)
        lam = lam[np.argsort(lam.imag)]
        keep = [lam[0]]
        for l in lam[1:]:
            if abs(l - keep[-1]) > 1e-6 * abs(l):
                keep.append(l)
        return np.array(keep), q


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="directory written by scripts/fe_brake.py")
    ap.add_argument("--fmin", type=float, default=500.0, help="lower end of the frequency band (Hz)")
    ap.add_argument("--fmax", type=float, default=8000.0,
                    help="upper end of the frequency band (Hz); a stronger coupling near 10-11 kHz goes unstable first if the band includes it (see README)")
    ap.add_argument("--shifts", type=int, default=5, help="number of shifts 2 pi i f across the band")
    ap.add_argument("--k", type=int, default=12, help="eigenvalues per shift")
    ap.add_argument("--mu-max", type=float, default=1.0, help="upper end of the mu scan")
    ap.add_argument("--dmu", type=float, default=0.1, help="mu scan step (an unstable window narrower than this can be missed)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a model.toml parameter (e.g. --set alpha=0), repeatable")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--eigen-at", type=float, metavar="MU",
                    help="only the eigenvalues in [--fmin, --fmax] at this mu: {\"eigenvalues\": [[re, im], ...]}")
    ap.add_argument("--free-disc", action="store_true",
                    help="DIR from fe_brake.py --free-disc: eigsh(K, M) vs free_disc_frequencies.json")
    a = ap.parse_args()
    t0 = time.time()
    if a.free_disc:
        mat = dict(stiffness="brake.sti", mass="brake.mas", dofs="brake.dof")
        dofs = read_dofs(os.path.join(a.dir, mat["dofs"]))
        n = len(dofs)
        K, M = read_sym(os.path.join(a.dir, "brake.sti"), n), read_sym(os.path.join(a.dir, "brake.mas"), n)
        with open(os.path.join(a.dir, "free_disc_frequencies.json")) as f:
            ref = json.load(f)["frequencies_hz"]
        w2 = sla.eigsh(K, k=len(ref), M=M, sigma=0.0, which="LM", return_eigenvectors=False)
        fz = np.sort(np.sqrt(np.abs(w2))) / (2 * math.pi)
        rel = np.abs(fz - np.array(ref)) / np.array(ref)
        res = dict(dofs=n, eigsh_hz=fz.tolist(), calculix_hz=ref, max_rel_diff=float(rel.max()))
        print(json.dumps(res) if a.json else "\n".join(f"{x:12.3f} {y:12.3f} {r:.1e}" for x, y, r in zip(fz, ref, rel)))
        return
    B = Brake(a.dir)
    for kv in a.set:
        k, v = kv.split("=")
        B.par[k] = float(v)
    B.law = [B.par[k] for k in B.model["contact_pairs"][0]["law"]]
    shifts = np.linspace(a.fmin, a.fmax, a.shifts)
    if a.eigen_at is not None:
        lam, _ = B.eigen(a.eigen_at, shifts, k=a.k)
        lam = lam[(lam.imag >= 2 * math.pi * a.fmin) & (lam.imag <= 2 * math.pi * a.fmax)]
        print(json.dumps(dict(mu=a.eigen_at, eigenvalues=[[float(l.real), float(l.imag)] for l in lam])))
        return

    def growth(mu, fs=shifts, k=a.k):
        lam, _ = B.eigen(mu, fs, k=k)
        band = lam[(lam.imag >= 2 * math.pi * a.fmin) & (lam.imag <= 2 * math.pi * a.fmax)]
        i = np.argmax(band.real)
        return band[i].real, band[i].imag / (2 * math.pi), band

    q0, its = B.equilibrium(B.par["mu"])
    g0 = B.D @ q0
    scan = []
    mu0 = f0 = None
    for mu in np.arange(0.0, a.mu_max + 1e-12, a.dmu):
        re_, f, lam = growth(mu)
        scan.append((float(mu), float(re_), float(f)))
        if not a.json:
            print(f"mu={mu:.3f} max Re={re_:+.4e} 1/s at {f:.1f} Hz", file=sys.stderr)
        if re_ > 0:
            break
    if len(scan) > 1 and scan[-1][1] > 0:
        # Refine on the modes that can cross in (lo, hi): those with Re > 0 at hi, plus
        # the band maximum at lo; one shift at each of their frequencies (k = 6).
        lo, hi = scan[-2][0], scan[-1][0]
        fc = sorted({round(l.imag / (2 * math.pi), 1) for l in lam if l.real > 0} | {round(scan[-2][2], 1)})
        mu0 = brentq(lambda m: growth(m, fc, 6)[0], lo, hi, xtol=1e-6)
        f0 = growth(mu0 + 1e-3, fc, 6)[1]
    qc, _ = B.equilibrium(mu0 if mu0 is not None else B.par["mu"])
    gc = B.D @ qc
    res = dict(dofs=B.n, pairs=B.npairs, mu_equilibrium=B.par["mu"], newton_iterations=its,
               q0_max_abs_m=float(np.abs(q0).max()), gap_min_m=float(g0.min()), gap_max_m=float(g0.max()),
               mu0=mu0, frequency_hz=f0, gap_min_at_mu0_m=float(gc.min()), gap_max_at_mu0_m=float(gc.max()), scan=scan, wall_s=round(time.time() - t0, 2))
    print(json.dumps(res) if a.json else json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
