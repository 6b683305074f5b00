#!/usr/bin/python3
"""Design exploration for scripts/fe_brake.py: dense eigenvalues over ALL frequencies.

    /usr/bin/python3 scripts/fe_design_scan.py --dofs 1000 --out out/d1 [--variant cycle-check] \
        [--set GEOM.tl=0.004 --set "DESIGNS.default=dict(g_ref=5e-6, shares=(0.5, 0.3, 0.2), zeta=0.01)"]
        [--mu 0.1:1.0:0.05]

Generates the brake with fe_brake.py's design constants overridden (module globals:
NAME=VALUE or DICT.key=VALUE), then, at each mu of the scan, the static equilibrium
(fe_brake_reference.Brake) and every eigenvalue of the first-order pencil
(dense, via the Cholesky factor of M: a standard eigenproblem of size 2n).  Prints the
unstable eigenvalues per mu, the first crossing (brentq on max Re), its transversality,
the growth at 1.05 mu0 and the next crossing at another frequency.
"""
import argparse, json, math, os, sys, time
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np
import scipy.linalg as sl
from scipy.optimize import brentq

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "reference"))
import fe_brake
import fe_brake_reference as ref


def apply_sets(sets):
    for kv in sets:
        k, v = kv.split("=", 1)
        v = eval(v)
        if "." in k:
            d, key = k.split(".", 1)
            getattr(fe_brake, d)[key] = v
        else:
            setattr(fe_brake, k, v)
    fe_brake.GEOM["tp"] = fe_brake.GEOM["tl"] + fe_brake.GEOM["tb"]


class Dense:
    def __init__(self, B):
        self.B = B
        M = B.M.toarray()
        self.L = sl.cholesky(M, lower=True)
        self.Li = sl.solve_triangular(self.L, np.eye(B.n), lower=True)
        a, b = B.par.get("alpha", 0.0), B.par.get("beta", 0.0)
        self.C = a * M + b * B.K.toarray()

    def eig(self, mu):
        B, n = self.B, self.B.n
        q, _ = B.equilibrium(mu)
        Kt = B.tangent(q, mu).toarray()
        Kh = self.Li @ Kt @ self.Li.T
        Ch = self.Li @ self.C @ self.Li.T
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Kh, -Ch]])
        lam = sl.eigvals(A, overwrite_a=True, check_finite=False)
        return lam[lam.imag > 1.0], q


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dofs", type=float, default=1000)
    ap.add_argument("--out", required=True)
    ap.add_argument("--pads", type=int, default=None)
    ap.add_argument("--variant", default="default", help="fe_brake.py --variant")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--mu", default="0.05:1.0:0.05")
    ap.add_argument("--no-gen", action="store_true")
    ap.add_argument("--par", action="append", default=[], help="model parameter override NAME=VALUE")
    a = ap.parse_args()
    apply_sets(a.set)
    t0 = time.time()
    if not a.no_gen:
        argv = ["--dofs", str(a.dofs), "--out", a.out, "--variant", a.variant] + (["--pads", str(a.pads)] if a.pads else [])
        sys.argv = ["fe_brake.py"] + argv
        fe_brake.main()
    B = ref.Brake(a.out)
    for kv in a.par:
        k, v = kv.split("=")
        B.par[k] = float(v)
    B.law = [B.par[k] for k in B.model["contact_pairs"][0]["law"]]
    D = Dense(B)
    lo, hi, st = (float(x) for x in a.mu.split(":"))
    mus = np.arange(lo, hi + 1e-9, st)
    cache = {}

    def E(mu):
        if mu not in cache:
            cache[mu] = D.eig(mu)
        return cache[mu]

    def maxre(mu, excl=None):
        lam, _ = E(mu)
        if excl is not None:
            lam = lam[np.abs(lam.imag / (2 * math.pi) - excl) > 0.03 * excl]
        return lam.real.max()

    lam0, q0 = E(0.0)
    print(f"n={B.n} pairs={B.npairs} gap0 min/max {(B.D@q0).min():.3e}/{(B.D@q0).max():.3e} m; "
          f"max Re at mu=0 {lam0.real.max():.3e}; fmax {lam0.imag.max()/2/math.pi:.0f} Hz; "
          f"t={time.time()-t0:.1f}s", flush=True)
    prev = 0.0
    mu0 = None
    for mu in mus:
        lam, q = E(mu)
        un = lam[lam.real > 0]
        g = B.D @ q
        print(f"mu={mu:.3f} gmin={g.min():.2e} unstable: " +
              ", ".join(f"{l.imag/2/math.pi:.0f}Hz({l.real:.1f})" for l in sorted(un, key=lambda l: -l.real)[:6]), flush=True)
        if len(un) and mu0 is None:
            mu0 = brentq(maxre, prev, mu, xtol=1e-5)
            break
        prev = mu
    res = dict(dofs=B.n)
    if mu0 is not None:
        lam, q = E(mu0 + 1e-4)
        l0 = lam[np.argmax(lam.real)]
        f0 = l0.imag / 2 / math.pi
        lamb, _ = E(mu0 - 1e-3)
        # transversality from a small step
        d = 2e-3
        r1 = maxre(mu0 + d)
        l105 = E(1.05 * mu0)[0]
        l105 = l105[np.argmax(l105.real)]
        res.update(mu0=mu0, f0=f0, transversality=(r1 - maxre(mu0)) / d,
                   re_105=l105.real, re_over_omega=l105.real / l105.imag, f_105=l105.imag / 2 / math.pi)
        # other unstable eigenvalues (another frequency) at 1.1 and 1.2 mu0; the crossing by brentq
        prev = mu0
        for fac in (1.1, 1.2):
            mu = fac * mu0
            if maxre(mu, f0) > 0:
                nxt = brentq(lambda m: maxre(m, f0), prev, mu, xtol=1e-4)
                lam, _ = E(mu)
                lam = lam[(np.abs(lam.imag / 2 / math.pi - f0) > 0.03 * f0) & (lam.real > 0)]
                res.update(next_mu=nxt, next_ratio=nxt / mu0, next_f=float(lam[np.argmax(lam.real)].imag / 2 / math.pi))
                break
            prev = mu
        else:
            res.update(next_ratio=">1.2")
        g = B.D @ E(mu0 + 1e-4)[1]
        res.update(gap_min_mu0=g.min(), gap_max_mu0=g.max())
    res["wall_s"] = round(time.time() - t0, 1)
    print(json.dumps(res), flush=True)


if __name__ == "__main__":
    main()
