#!/usr/bin/python3
"""Independent numpy/scipy reference implementation of the bundled brake model.

This is a transcription of /work/docs/model.md (the 15-DOF
rotor/stator brake of Sinou, Thouverez & Jezequel, as whirl ships it under the
name ``brake-sinou2004``) written without looking at the C++ code.  It is used
only as a test and benchmark reference:

* ``hopf``     static equilibrium, state matrix, Hopf point in mu (or in any
               other model parameter at fixed mu) by bracketing + brentq;
* ``simulate`` scipy solve_ivp(DOP853) from the equilibrium plus a small
               perturbation along the unstable mode, wall time around
               solve_ivp only;
* ``orbit``    periodic orbit by single shooting (Newton on (y0, T), phase
               condition, monodromy from the variational equations), Floquet
               multipliers;
* ``branch``   natural-parameter continuation of the periodic orbit in mu;
* ``selfcheck`` contact integrals against scipy dblquad, analytic Jacobian
               against central finite differences.

Run with Debian's interpreter: ``/usr/bin/python3 brake_reference.py hopf --json``.

Contact integrals (derived by hand, checked against dblquad in ``selfcheck``).
With u = xs - xr, a = ths - thr, b = pss - psr, rho = a^2 + b^2, the
interpenetration x = u - r sin(t) a - r cos(t) b and <f> = int int f r dr dt
over R_i <= r <= R_o, 0 <= t < 2 pi, A_k = pi (R_o^k - R_i^k):

    <1> = A2, <r> = 2 A3 / 3, <(r sin)^2> = <(r cos)^2> = A4 / 4,
    <r (r sin)^2> = A5 / 5, <(r sin)^4> = A6 / 8, <(r sin)^2 (r cos)^2> = A6 / 24

    F_X   = <N>        = A2 (K1 u + K2 u^2 + K3 u^3) + (A4/4) rho (K2 + 3 K3 u)
    <N r sin>          = -a B,   <N r cos> = -b B,
    B     = (A4/4) (K1 + 2 K2 u + 3 K3 u^2) + (A6/8) K3 rho
    M_X/mu = <N r>     = (2 A3/3) (K1 u + K2 u^2 + K3 u^3) + (A5/5) rho (K2 + 3 K3 u)

Generalised forces: Q_xs = -F_X, Q_xr = +F_X, Q_ths = -Q_thr = <N r sin>,
Q_pss = -Q_psr = <N r cos>, Q_phis = mu <N r>.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy import integrate, linalg, optimize

# --------------------------------------------------------------------------
# Model definition (docs/model.md, typed by hand, SI units)
# --------------------------------------------------------------------------

DOFS = ["xs", "ths", "pss", "phis", "xr", "thr", "psr",
        "yb", "thb", "zb", "psb", "ya", "tha", "za", "psa"]
NDOF = len(DOFS)
NSTATE = 2 * NDOF
IDX = {name: i for i, name in enumerate(DOFS)}

DEFAULT_PARAMS = {
    # geometry
    "R_o": 0.076, "R_i": 0.024, "n_piston": 6.0, "R_po": 0.015, "R_pi": 0.0075,
    "d_e": 0.01, "R_e": 0.064, "alpha": 0.005,
    # contact
    "K1": 4.6e8, "K2": 4.8e11, "K3": 9.5e16, "mu": 0.0,
    # load
    "P": 1.0e6,
    # inertias
    "ms": 5.0, "mr": 5.0, "I_thr": 0.35, "I_psr": 0.35, "I_ths": 0.28,
    "I_pss": 0.28, "I_phis": 0.35, "ma": 67.5, "mb": 185.0, "Ia": 1.2, "Ib": 0.7,
    # stiffness
    "K_ths": 2.25e6, "K_pss": 2.25e6, "K_as": 3.3e8, "K_br": 3.3e8, "K_rr": 1.2e7,
    "K_psab": 4.5e6, "K_thab": 4.5e6, "K_yab": 3.25e8, "K_zab": 3.25e8,
    "K_a11": 1.8e9, "K_a12": 2.1e8, "K_a22": 4.3e7, "K_b11": 8.9e7,
    "K_b12": 2.5e7, "K_b22": 9.6e6, "K_rod": 1.0e8,
    "K_phis": 2.8e7,  # listed in the paper, unused (docs/model.md / errata 2)
    # damping
    "C_phis": 15.0, "C_xs": 60.0, "C_xr": 120.0, "C_as": 1200.0, "C_br": 1500.0,
    "C_psab": 1.0, "C_thab": 1.0, "C_yab": 1500.0, "C_zab": 1500.0,
    "C_a11": 6900.0, "C_b11": 6900.0, "C_a22": 2.0, "C_b22": 2.0,
}


class BrakeModel:
    """The 15-DOF brake of docs/model.md: M q'' + C q' + (K_s + K_rod) q = F_hyd + Q(q; mu)."""

    def __init__(self, params=None, **overrides):
        p = dict(DEFAULT_PARAMS)
        if params:
            p.update(params)
        p.update(overrides)
        unknown = set(p) - set(DEFAULT_PARAMS)
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}; "
                             f"known: {sorted(DEFAULT_PARAMS)}")
        self.p = p
        self._build()

    # ---- assembly -------------------------------------------------------
    def _build(self):
        p = self.p
        i = IDX
        m = np.zeros(NDOF)
        m[i["xs"]] = p["ms"]; m[i["ths"]] = p["I_ths"]; m[i["pss"]] = p["I_pss"]
        m[i["phis"]] = p["I_phis"]; m[i["xr"]] = p["mr"]; m[i["thr"]] = p["I_thr"]
        m[i["psr"]] = p["I_psr"]; m[i["yb"]] = p["mb"]; m[i["thb"]] = p["Ib"]
        m[i["zb"]] = p["mb"]; m[i["psb"]] = p["Ib"]; m[i["ya"]] = p["ma"]
        m[i["tha"]] = p["Ia"]; m[i["za"]] = p["ma"]; m[i["psa"]] = p["Ia"]
        self.m = m
        self.minv = 1.0 / m

        K = np.zeros((NDOF, NDOF))
        C = np.zeros((NDOF, NDOF))

        def ground(M, dof, val):
            M[i[dof], i[dof]] += val

        def between(M, d1, d2, val):
            a, b = i[d1], i[d2]
            M[a, a] += val; M[b, b] += val
            M[a, b] -= val; M[b, a] -= val

        def couple(M, d1, d2, val):
            a, b = i[d1], i[d2]
            M[a, b] += val; M[b, a] += val

        # springs to ground
        ground(K, "ths", p["K_ths"]); ground(K, "pss", p["K_pss"])
        ground(K, "xr", p["K_rr"])
        for d in ("yb", "zb"):
            ground(K, d, p["K_b11"]); ground(C, d, p["C_b11"])
        for d in ("thb", "psb"):
            ground(K, d, p["K_b22"]); ground(C, d, p["C_b22"])
        for d in ("ya", "za"):
            ground(K, d, p["K_a11"]); ground(C, d, p["C_a11"])
        for d in ("tha", "psa"):
            ground(K, d, p["K_a22"]); ground(C, d, p["C_a22"])
        ground(C, "xs", p["C_xs"]); ground(C, "phis", p["C_phis"])
        ground(C, "xr", p["C_xr"])
        # shaft couplings K_12 = K_21
        couple(K, "yb", "thb", p["K_b12"]); couple(K, "zb", "psb", p["K_b12"])
        couple(K, "ya", "tha", p["K_a12"]); couple(K, "za", "psa", p["K_a12"])
        # springs/dampers between DOFs
        for (d1, d2, k, c) in (("ths", "tha", "K_as", "C_as"),
                               ("pss", "psa", "K_as", "C_as"),
                               ("thr", "thb", "K_br", "C_br"),
                               ("psr", "psb", "K_br", "C_br"),
                               ("ya", "yb", "K_yab", "C_yab"),
                               ("za", "zb", "K_zab", "C_zab"),
                               ("tha", "thb", "K_thab", "C_thab"),
                               ("psa", "psb", "K_psab", "C_psab")):
            between(K, d1, d2, p[k]); between(C, d1, d2, p[c])
        # brake rod from its elongation
        ca, sa = math.cos(p["alpha"]), math.sin(p["alpha"])
        g = np.zeros(NDOF)
        g[i["phis"]] = p["R_e"] * ca
        g[i["pss"]] = -p["d_e"] * ca
        g[i["xs"]] = sa
        g[i["ths"]] = -p["R_e"] * sa
        self.g_rod = g
        K += p["K_rod"] * np.outer(g, g)
        self.K = K
        self.C = C

        F = np.zeros(NDOF)
        F[i["xs"]] = p["P"] * p["n_piston"] * math.pi * (p["R_po"] ** 2 - p["R_pi"] ** 2)
        self.F = F

        Ak = {k: math.pi * (p["R_o"] ** k - p["R_i"] ** k) for k in (2, 3, 4, 5, 6)}
        self.A = Ak
        # contact constants for the fast scalar path
        self._c = (Ak[2], 2.0 * Ak[3] / 3.0, Ak[4] / 4.0, Ak[5] / 5.0, Ak[6] / 8.0,
                   p["K1"], p["K2"], p["K3"])

        # linear part of the state-space RHS
        Alin = np.zeros((NSTATE, NSTATE))
        Alin[:NDOF, NDOF:] = np.eye(NDOF)
        Alin[NDOF:, :NDOF] = -self.minv[:, None] * K
        Alin[NDOF:, NDOF:] = -self.minv[:, None] * C
        self.Alin = Alin
        b0 = np.zeros(NSTATE)
        b0[NDOF:] = self.minv * F
        self.b0 = b0
        ix = i
        self._qidx = np.array([ix["xs"], ix["ths"], ix["pss"], ix["phis"],
                               ix["xr"], ix["thr"], ix["psr"]])
        self._vidx = NDOF + self._qidx
        self._minv7 = self.minv[self._qidx]

    # ---- contact ---------------------------------------------------------
    def contact_resultants(self, u, a, b):
        """(F_X, <N r sin>, <N r cos>, <N r>) from the closed forms (module doc)."""
        A2, A3c, A4c, A5c, A6c, K1, K2, K3 = self._c
        rho = a * a + b * b
        pu = K1 * u + K2 * u * u + K3 * u * u * u
        lin = K2 + 3.0 * K3 * u
        FX = A2 * pu + A4c * rho * lin
        B = A4c * (K1 + 2.0 * K2 * u + 3.0 * K3 * u * u) + A6c * K3 * rho
        G = A3c * pu + A5c * rho * lin
        return FX, -a * B, -b * B, G

    def contact_forces(self, q, mu=None):
        """Generalised contact forces Q(q; mu), length 15."""
        mu = self.p["mu"] if mu is None else mu
        i = IDX
        u = q[i["xs"]] - q[i["xr"]]
        a = q[i["ths"]] - q[i["thr"]]
        b = q[i["pss"]] - q[i["psr"]]
        FX, S, Cc, G = self.contact_resultants(u, a, b)
        Q = np.zeros(NDOF)
        Q[i["xs"]] = -FX; Q[i["xr"]] = FX
        Q[i["ths"]] = S; Q[i["thr"]] = -S
        Q[i["pss"]] = Cc; Q[i["psr"]] = -Cc
        Q[i["phis"]] = mu * G
        return Q

    def contact_jacobian(self, q, mu=None):
        """Analytic dQ/dq (15 x 15)."""
        mu = self.p["mu"] if mu is None else mu
        A2, A3c, A4c, A5c, A6c, K1, K2, K3 = self._c
        i = IDX
        u = q[i["xs"]] - q[i["xr"]]
        a = q[i["ths"]] - q[i["thr"]]
        b = q[i["pss"]] - q[i["psr"]]
        rho = a * a + b * b
        dpu = K1 + 2.0 * K2 * u + 3.0 * K3 * u * u
        lin = K2 + 3.0 * K3 * u
        # d/d(u, a, b) of F_X, S = -aB, Cc = -bB, G
        dF = np.array([A2 * dpu + 3.0 * K3 * A4c * rho, 2.0 * A4c * a * lin, 2.0 * A4c * b * lin])
        B = A4c * dpu + A6c * K3 * rho
        dB = np.array([A4c * (2.0 * K2 + 6.0 * K3 * u), 2.0 * A6c * K3 * a, 2.0 * A6c * K3 * b])
        dS = -a * dB - np.array([0.0, B, 0.0])
        dC = -b * dB - np.array([0.0, 0.0, B])
        dG = np.array([A3c * dpu + 3.0 * K3 * A5c * rho, 2.0 * A5c * a * lin, 2.0 * A5c * b * lin])
        # L: d(u, a, b)/dq
        L = np.zeros((3, NDOF))
        L[0, i["xs"]] = 1; L[0, i["xr"]] = -1
        L[1, i["ths"]] = 1; L[1, i["thr"]] = -1
        L[2, i["pss"]] = 1; L[2, i["psr"]] = -1
        J = np.zeros((NDOF, NDOF))
        J[i["xs"]] = -dF @ L; J[i["xr"]] = dF @ L
        J[i["ths"]] = dS @ L; J[i["thr"]] = -dS @ L
        J[i["pss"]] = dC @ L; J[i["psr"]] = -dC @ L
        J[i["phis"]] = mu * (dG @ L)
        return J

    def contact_dmu(self, q):
        """dQ/dmu at fixed q."""
        i = IDX
        u = q[i["xs"]] - q[i["xr"]]
        a = q[i["ths"]] - q[i["thr"]]
        b = q[i["pss"]] - q[i["psr"]]
        d = np.zeros(NDOF)
        d[i["phis"]] = self.contact_resultants(u, a, b)[3]
        return d

    # ---- state space -------------------------------------------------
    def make_rhs(self, mu=None):
        """Fast y' = f(y) closure for solve_ivp (scalar contact, one 30x30 matvec)."""
        mu = self.p["mu"] if mu is None else float(mu)
        Alin, b0 = self.Alin, self.b0
        A2, A3c, A4c, A5c, A6c, K1, K2, K3 = self._c
        vidx = self._vidx
        mi = self._minv7
        sc = np.empty(7)

        def rhs(t, y):
            u = y[0] - y[4]
            a = y[1] - y[5]
            b = y[2] - y[6]
            rho = a * a + b * b
            pu = u * (K1 + u * (K2 + u * K3))
            lin = K2 + 3.0 * K3 * u
            FX = A2 * pu + A4c * rho * lin
            B = A4c * (K1 + u * (2.0 * K2 + 3.0 * K3 * u)) + A6c * K3 * rho
            G = A3c * pu + A5c * rho * lin
            # order of _qidx: xs ths pss phis xr thr psr
            sc[0] = -FX; sc[1] = -a * B; sc[2] = -b * B; sc[3] = mu * G
            sc[4] = FX; sc[5] = a * B; sc[6] = b * B
            dy = Alin @ y + b0
            dy[vidx] += mi * sc
            return dy

        return rhs

    def state_jacobian(self, y, mu=None):
        """d f / d y (30 x 30)."""
        J = self.Alin.copy()
        J[NDOF:, :NDOF] += self.minv[:, None] * self.contact_jacobian(y[:NDOF], mu)
        return J

    def rhs_full(self, y, mu=None):
        """Plain (slow, clear) y' = f(y) used to check make_rhs."""
        q, v = y[:NDOF], y[NDOF:]
        acc = self.minv * (self.F + self.contact_forces(q, mu) - self.K @ q - self.C @ v)
        return np.concatenate([v, acc])

    # ---- equilibrium ---------------------------------------------------
    def equilibrium(self, mu=None, q0=None, tol=1e-13, max_iter=50):
        """Newton on R(q) = K q - F - Q(q) with backtracking and load stepping.

        Returns (q, info) with info = {iterations, residual, load_steps}.
        tol is relative to |F|."""
        mu = self.p["mu"] if mu is None else mu
        Fn = np.linalg.norm(self.F) or 1.0

        def newton(q, lam):
            F = lam * self.F
            r = self.K @ q - F - self.contact_forces(q, mu)
            it = 0
            for it in range(1, max_iter + 1):
                Kt = self.K - self.contact_jacobian(q, mu)
                dq = np.linalg.solve(Kt, -r)
                step = 1.0
                rn0 = np.linalg.norm(r)
                for _ in range(30):
                    qn = q + step * dq
                    rn = self.K @ qn - F - self.contact_forces(qn, mu)
                    if np.linalg.norm(rn) < rn0 or np.linalg.norm(rn) < tol * Fn:
                        break
                    step *= 0.5
                q, r = qn, rn
                if np.linalg.norm(r) < tol * Fn and np.max(np.abs(step * dq)) < 1e-15 + 1e-12 * np.max(np.abs(q)):
                    return q, True, it, np.linalg.norm(r)
                if np.linalg.norm(r) < 0.1 * tol * Fn:
                    return q, True, it, np.linalg.norm(r)
            return q, np.linalg.norm(r) < 1e3 * tol * Fn, it, np.linalg.norm(r)

        q = np.zeros(NDOF) if q0 is None else np.array(q0, float)
        q1, ok, it, res = newton(q, 1.0)
        steps = 1
        if not ok:
            q = np.zeros(NDOF)
            total = 0
            for lam in np.linspace(0.1, 1.0, 10):
                q, ok, it, res = newton(q, lam)
                total += it
                if not ok:
                    raise RuntimeError(f"equilibrium: load stepping failed at lambda={lam}, residual {res}")
            q1, it, steps = q, total, 10
        return q1, {"iterations": it, "residual": float(res), "load_steps": steps}

    def state_matrix(self, q, mu=None):
        y = np.concatenate([q, np.zeros(NDOF)])
        return self.state_jacobian(y, mu)


def with_param(model, name, value):
    p = dict(model.p)
    p[name] = value
    return BrakeModel(p)


# --------------------------------------------------------------------------
# Linear stability, Hopf point
# --------------------------------------------------------------------------

def eigen_at(model, pname, pval, q_start=None):
    """Equilibrium and eigenvalues with parameter pname = pval."""
    if pname == "mu":
        mdl = model
        mu = pval
    else:
        mdl = with_param(model, pname, pval)
        mu = model.p["mu"]
    q, info = mdl.equilibrium(mu=mu, q0=q_start)
    A = mdl.state_matrix(q, mu)
    lam, V = linalg.eig(A)
    return q, lam, V, A, mdl, mu


def find_hopf(model, pname="mu", lo=0.0, hi=1.0, nscan=101):
    """Scan pname over [lo, hi], track eigenvalues by continuity, find the first
    pair whose real part changes sign from - to +, refine with brentq (xtol 1e-14)."""
    grid = np.linspace(lo, hi, nscan)
    q = None
    prev_lam = None
    prev_p = None
    bracket = None
    for pv in grid:
        q, lam, V, A, mdl, mu = eigen_at(model, pname, pv, q)
        lam = lam[np.imag(lam) > 0]  # one member of each pair (no real eigenvalues expected)
        if prev_lam is not None:
            # match previous and current eigenvalues (optimal assignment on |dlambda|;
            # nearest-neighbour alone fails on the nearly degenerate y/z pairs)
            if len(lam) != len(prev_lam):
                raise RuntimeError("find_hopf: a pair became real during the scan; refine the range")
            rows, cols = optimize.linear_sum_assignment(np.abs(prev_lam[:, None] - lam[None, :]))
            cur = lam[cols[np.argsort(rows)]]
            cross = np.where((np.real(prev_lam) < 0) & (np.real(cur) >= 0))[0]
            if len(cross):
                k = cross[int(np.argmin(np.abs(np.real(cur[cross]))))]
                bracket = (prev_p, pv, prev_lam[k], cur[k])
                break
            lam = cur
        prev_lam = lam
        prev_p = pv
    if bracket is None:
        return {"status": "NoHopf", "message": f"no crossing of the imaginary axis for {pname} in [{lo}, {hi}]"}
    a, b, la, lb = bracket
    ref = {"lam": (la + lb) / 2}
    qref = {"q": q}

    def sigma(pv):
        qq, lam, V, A, mdl, mu = eigen_at(model, pname, pv, qref["q"])
        lam = lam[np.imag(lam) > 0]
        k = int(np.argmin(np.abs(lam - ref["lam"])))
        return float(np.real(lam[k]))

    # refine the tracking reference inside the bracket
    p0, r = optimize.brentq(sigma, a, b, xtol=1e-14, rtol=4 * np.finfo(float).eps,
                            maxiter=200, full_output=True)
    q0, lam, V, A, mdl, mu = eigen_at(model, pname, p0, qref["q"])
    pos = np.where(np.imag(lam) > 0)[0]
    k = pos[int(np.argmin(np.abs(lam[pos] - ref["lam"])))]
    lam0 = lam[k]
    others = np.delete(lam, [k, int(np.argmin(np.abs(lam - np.conj(lam0))))])
    margin = float(np.min(np.abs(np.real(others))))
    # transversality d sigma / dp by central differences of the tracked eigenvalue
    h = 1e-6 * max(1.0, abs(p0))
    dsig = (sigma(p0 + h) - sigma(p0 - h)) / (2 * h)
    return {
        "status": "Converged",
        "parameter": pname,
        "critical_value": float(p0),
        "mu": float(p0) if pname == "mu" else float(model.p["mu"]),
        "frequency_hz": float(np.imag(lam0) / (2 * math.pi)),
        "omega_rad_s": float(np.imag(lam0)),
        "real_part_at_critical": float(np.real(lam0)),
        "dsigma_dp": float(dsig),
        "margin_nearest_other": margin,
        "brentq_iterations": int(r.iterations),
        "equilibrium": {d: float(q0[j]) for j, d in enumerate(DOFS)},
        "gap_xs_minus_xr": float(q0[IDX["xs"]] - q0[IDX["xr"]]),
        "bracket": [float(a), float(b)],
        "_eigvec": V[:, k], "_lam": lam0, "_q0": q0,
    }


def unstable_mode(model, mu, q):
    """Eigenvalue with the largest real part and its eigenvector (unit 2-norm,
    largest-modulus component real positive)."""
    A = model.state_matrix(q, mu)
    lam, V = linalg.eig(A)
    k = int(np.argmax(np.real(lam) + 1e-9 * np.sign(np.imag(lam))))
    if np.imag(lam[k]) < 0:
        k = int(np.argmin(np.abs(lam - np.conj(lam[k]))))
    phi = V[:, k] / np.linalg.norm(V[:, k])
    j = int(np.argmax(np.abs(phi)))
    phi *= np.conj(phi[j]) / abs(phi[j])
    return lam[k], phi


# --------------------------------------------------------------------------
# Time integration
# --------------------------------------------------------------------------

def _refined_extrema(x):
    """Max and min of uniformly sampled periodic x, refined by a parabola
    through the three samples around each discrete extremum (error O(h^4))."""
    out = []
    n = len(x)
    for k, sgn in ((int(np.argmax(x)), 1.0), (int(np.argmin(x)), -1.0)):
        xm, x0, xp = x[(k - 1) % n], x[k], x[(k + 1) % n]
        den = xm - 2.0 * x0 + xp
        out.append(x0 - 0.125 * (xp - xm) ** 2 / den if den != 0.0 else x0)
    return out


def cycle_stats(Y, q_eq):
    """Half peak-to-peak and mean offset of each DOF over uniform samples that
    cover an integer number of periods (endpoint excluded, so the mean is exact
    to the interpolant's accuracy)."""
    X = Y[:NDOF]
    hp = np.empty(NDOF)
    for k in range(NDOF):
        mx, mn = _refined_extrema(X[k])
        hp[k] = 0.5 * (mx - mn)
    mean = X.mean(axis=1) - q_eq
    return hp, mean


def estimate_period(t, x):
    """Period from upward mean crossings (linear interpolation) of x(t)."""
    xm = x - x.mean()
    s = np.where((xm[:-1] < 0) & (xm[1:] >= 0))[0]
    if len(s) < 3:
        return float("nan")
    tc = t[s] - xm[s] * (t[s + 1] - t[s]) / (xm[s + 1] - xm[s])
    return float((tc[-1] - tc[0]) / (len(tc) - 1))


def initial_state(model, mu, q_eq, perturbation):
    """Equilibrium + perturbation * Re(phi) / max|Re(phi)[:15]| (phi: unstable mode)."""
    lam, phi = unstable_mode(model, mu, q_eq)
    pr = np.real(phi)
    y0 = np.concatenate([q_eq, np.zeros(NDOF)]) + perturbation * pr / np.max(np.abs(pr[:NDOF]))
    return y0, lam


def simulate(model, mu, t_end=14.0, rtol=1e-8, atol=1e-12, perturbation=1e-6,
             samples_per_period=200, last_periods=20, settle_tol=1e-4, q_eq=None):
    """DOP853 from the equilibrium plus a perturbation along the unstable mode.

    Two solve_ivp calls (wall time = their sum): [0, t1] keeping only the
    natural step points (no interpolation, so nfev is the integrator's own),
    then [t1, t_end] with dense output, t_end - t1 = 3 * last_periods + 5
    linear periods.  Amplitudes and means come from the last `last_periods`
    periods sampled uniformly (samples_per_period per period); `settled` when
    the phis half peak-to-peak of that window and of the window before it
    differ by less than settle_tol (relative)."""
    if q_eq is None:
        q_eq, _ = model.equilibrium(mu=mu)
    y0, lam = initial_state(model, mu, q_eq, perturbation)
    f0 = abs(np.imag(lam)) / (2 * math.pi)
    T0 = 1.0 / f0
    rhs = model.make_rhs(mu)
    t1 = max(0.0, t_end - (3 * last_periods + 5) * T0)
    wall = 0.0
    cpu = 0.0
    nfev = 0
    env_t, env_a = [], []
    y1 = y0
    if t1 > 0:
        w0, c0 = time.perf_counter(), time.process_time()
        s1 = integrate.solve_ivp(rhs, (0.0, t1), y0, method="DOP853", rtol=rtol, atol=atol)
        wall += time.perf_counter() - w0
        cpu += time.process_time() - c0
        if not s1.success:
            raise RuntimeError("solve_ivp failed: " + s1.message)
        nfev += s1.nfev
        y1 = s1.y[:, -1]
        # coarse envelope of phis from the step points, in blocks of ~0.25 s
        j = IDX["phis"]
        edges = np.arange(0.0, t1 + 1e-12, 0.25)
        for a, b in zip(edges[:-1], edges[1:]):
            sel = (s1.t >= a) & (s1.t < b)
            if np.any(sel):
                x = s1.y[j, sel]
                env_t.append(float(b)); env_a.append(float(0.5 * (x.max() - x.min())))
        del s1
    w0, c0 = time.perf_counter(), time.process_time()
    s2 = integrate.solve_ivp(rhs, (t1, t_end), y1, method="DOP853", rtol=rtol, atol=atol,
                             dense_output=True)
    wall += time.perf_counter() - w0
    cpu += time.process_time() - c0
    if not s2.success:
        raise RuntimeError("solve_ivp failed: " + s2.message)
    nfev += s2.nfev
    tt = np.linspace(t1, t_end, int((t_end - t1) / T0 * 50) + 1)
    T = estimate_period(tt, s2.sol(tt)[IDX["phis"]])
    windows = []
    for k in range(3):
        ts = np.linspace(t_end - (k + 1) * last_periods * T, t_end - k * last_periods * T,
                         last_periods * samples_per_period, endpoint=False)
        windows.append((ts, s2.sol(ts)))
    hp, mean = cycle_stats(windows[0][1], q_eq)
    hp1, _ = cycle_stats(windows[1][1], q_eq)
    hp2, _ = cycle_stats(windows[2][1], q_eq)
    j = IDX["phis"]
    change = abs(hp[j] - hp1[j]) / max(hp[j], 1e-300)
    change2 = abs(hp1[j] - hp2[j]) / max(hp1[j], 1e-300)
    # a decaying response changes by |sigma| * 20 T per window, so it fails this test
    settled = bool(change < settle_tol and hp[j] > 1e-12)
    tw, Yw = windows[0]
    # first envelope time after which the phis amplitude stays within 1 % of its final value
    settle_time = None
    ea = np.array(env_a)
    if len(ea):
        bad = np.where(np.abs(ea - hp[j]) > 0.01 * hp[j])[0]
        settle_time = float(env_t[bad[-1] + 1]) if len(bad) and bad[-1] + 1 < len(ea) else \
            (float(env_t[0]) if not len(bad) else None)
    return {
        "mu": float(mu),
        "frequency_hz": float(1.0 / T),
        "linear_frequency_hz": float(f0),
        "growth_rate_1_s": float(np.real(lam)),
        "half_peak_to_peak": {d: float(hp[k]) for k, d in enumerate(DOFS)},
        "mean_offset": {d: float(mean[k]) for k, d in enumerate(DOFS)},
        "settled": settled,
        "relative_change_last_windows": [float(change), float(change2)],
        "wall_s": float(wall),
        "cpu_s": float(cpu),
        "nfev": int(nfev),
        "t_end": float(t_end), "rtol": rtol, "atol": atol,
        "perturbation": perturbation,
        "settle_time_1pct_s": settle_time,
        "envelope_phis": {"t": env_t, "half_peak_to_peak": env_a},
        "equilibrium": {d: float(q_eq[k]) for k, d in enumerate(DOFS)},
        "_tf": tw, "_Yf": Yw, "_T": T, "_q_eq": q_eq,
    }


# --------------------------------------------------------------------------
# Periodic orbit: single shooting with monodromy from the variational equations
# --------------------------------------------------------------------------

def make_variational_rhs(model, mu):
    f = model.make_rhs(mu)
    A2, A3c, A4c, A5c, A6c, K1, K2, K3 = model._c
    Alin = model.Alin
    i = IDX

    def rhs(t, z):
        y = z[:NSTATE]
        Phi = z[NSTATE:].reshape(NSTATE, NSTATE)
        dy = f(t, y)
        J = Alin.copy()
        J[NDOF:, :NDOF] += model.minv[:, None] * model.contact_jacobian(y[:NDOF], mu)
        return np.concatenate([dy, (J @ Phi).ravel()])

    return rhs


def flow(model, mu, y0, T, rtol=1e-11, atol=1e-15, with_monodromy=True, dense=False):
    if with_monodromy:
        z0 = np.concatenate([y0, np.eye(NSTATE).ravel()])
        sol = integrate.solve_ivp(make_variational_rhs(model, mu), (0.0, T), z0,
                                  method="DOP853", rtol=rtol, atol=atol, dense_output=dense)
        yT = sol.y[:NSTATE, -1]
        Phi = sol.y[NSTATE:, -1].reshape(NSTATE, NSTATE)
        return yT, Phi, sol
    sol = integrate.solve_ivp(model.make_rhs(mu), (0.0, T), y0, method="DOP853",
                              rtol=rtol, atol=atol, dense_output=dense)
    return sol.y[:, -1], None, sol


def shoot(model, mu, y0, T, phase_index=None, tol=1e-10, max_iter=20, rtol=1e-11,
          atol=1e-15, verbose=False):
    """Newton on (y0, T): y(T; y0) - y0 = 0, y0[phase_index] = 0 (a velocity)."""
    if phase_index is None:
        phase_index = NDOF + IDX["phis"]  # phis velocity zero at t = 0
    f = model.make_rhs(mu)
    y0 = np.array(y0, float)
    scale = np.maximum(np.abs(y0), 1e-300)
    # scaling for the residual norm: per-component orbit size
    hist = []
    for it in range(1, max_iter + 1):
        yT, Phi, _ = flow(model, mu, y0, T, rtol, atol)
        r = yT - y0
        nrm = np.linalg.norm(r) / np.linalg.norm(y0)
        hist.append(float(nrm))
        if verbose:
            print(f"  shoot it {it}: |y(T)-y0|/|y0| = {nrm:.3e}, T = {T:.12g}", file=sys.stderr)
        if nrm < tol:
            return y0, T, Phi, {"iterations": it, "residual": float(nrm), "history": hist}
        Jm = np.zeros((NSTATE + 1, NSTATE + 1))
        Jm[:NSTATE, :NSTATE] = Phi - np.eye(NSTATE)
        Jm[:NSTATE, NSTATE] = f(T, yT)
        Jm[NSTATE, phase_index] = 1.0
        rhs = np.concatenate([-r, [-y0[phase_index]]])
        d = np.linalg.solve(Jm, rhs)
        # damped Newton: bound the step (a wild step makes the cubic contact
        # stiff and the integration endless), then halve until |r| decreases
        lam = min(1.0, 0.25 * np.linalg.norm(y0) / max(np.linalg.norm(d[:NSTATE]), 1e-300),
                  0.2 * T / max(abs(d[NSTATE]), 1e-300))
        for _ in range(8):
            yt, Tt = y0 + lam * d[:NSTATE], T + lam * d[NSTATE]
            if lam == 1.0 and nrm < 1e-3:
                break  # close to the solution: take the full step
            yTt, _, _ = flow(model, mu, yt, Tt, rtol, atol, with_monodromy=False)
            if np.linalg.norm(yTt - yt) / np.linalg.norm(yt) < nrm:
                break
            lam *= 0.5
        else:
            return y0, T, Phi, {"iterations": it, "residual": float(nrm), "history": hist,
                                "failed": True, "message": "line search failed: start too far from an orbit"}
        y0, T = yt, Tt
    yT, Phi, _ = flow(model, mu, y0, T, rtol, atol)
    nrm = np.linalg.norm(yT - y0) / np.linalg.norm(y0)
    return y0, T, Phi, {"iterations": max_iter, "residual": float(nrm), "history": hist,
                        "failed": nrm >= tol}


def section_start(tf, Yf, T):
    """A state on the section phis' = 0 (phis at its maximum) near the end of a run."""
    v = Yf[NDOF + IDX["phis"]]
    s = np.where((v[:-1] > 0) & (v[1:] <= 0))[0]
    k = s[-2] if len(s) >= 2 else len(v) - 1
    w = v[k] / (v[k] - v[k + 1])
    return Yf[:, k] * (1 - w) + Yf[:, k + 1] * w


def orbit_stats(model, mu, y0, T, q_eq, nsamp=4000):
    _, _, sol = flow(model, mu, y0, T, rtol=1e-11, atol=1e-15, with_monodromy=False, dense=True)
    t = np.linspace(0.0, T, nsamp, endpoint=False)
    Y = sol.sol(t)
    hp, mean = cycle_stats(Y, q_eq)
    # refine extrema: maximise/minimise the dense interpolant around the sampled ones
    X = Y[:NDOF]
    for k in range(NDOF):
        vals = []
        for arg, sgn in ((np.argmax(X[k]), -1.0), (np.argmin(X[k]), 1.0)):
            tc = t[arg]
            res = optimize.minimize_scalar(lambda s: sgn * sol.sol(s)[k],
                                           bracket=None, bounds=(tc - T / nsamp, tc + T / nsamp),
                                           method="bounded", options={"xatol": 1e-12 * T})
            vals.append(-sgn * res.fun if sgn < 0 else res.fun)
        hp[k] = 0.5 * (max(vals[0], X[k].max()) - min(vals[1], X[k].min()))
    # contact validity: min normal stress over the annulus rim points
    return hp, mean, Y


def orbit_from_simulation(model, mu, sim, verbose=False, tol=1e-10):
    y0 = section_start(sim["_tf"], sim["_Yf"], sim["_T"])
    y0[NDOF + IDX["phis"]] = 0.0
    return shoot(model, mu, y0, sim["_T"], tol=tol, verbose=verbose)


def orbit_result(model, mu, y0, T, Phi, info, q_eq):
    hp, mean, Y = orbit_stats(model, mu, y0, T, q_eq)
    mult = np.linalg.eigvals(Phi)
    mod = np.abs(mult)
    order = np.argsort(-mod)
    k1 = int(np.argmin(np.abs(mult - 1.0)))
    nontriv = np.delete(mult, k1)
    # minimum interpenetration over the orbit at the rim (the contact assumption)
    u = Y[IDX["xs"]] - Y[IDX["xr"]]
    a = Y[IDX["ths"]] - Y[IDX["thr"]]
    b = Y[IDX["pss"]] - Y[IDX["psr"]]
    xmin = np.min(u - model.p["R_o"] * np.sqrt(a * a + b * b))
    return {
        "mu": float(mu),
        "period_s": float(T),
        "frequency_hz": float(1.0 / T),
        "half_peak_to_peak": {d: float(hp[k]) for k, d in enumerate(DOFS)},
        "mean_offset": {d: float(mean[k]) for k, d in enumerate(DOFS)},
        "floquet_moduli": [float(x) for x in mod[order]],
        "floquet_multipliers": [[float(np.real(x)), float(np.imag(x))] for x in mult[order]],
        "trivial_multiplier": [float(np.real(mult[k1])), float(np.imag(mult[k1]))],
        "max_nontrivial_modulus": float(np.max(np.abs(nontriv))),
        "residual": info["residual"],
        "newton_iterations": info["iterations"],
        "min_interpenetration_m": float(xmin),
        "permanent_contact": bool(xmin > 0),
        "equilibrium": {d: float(q_eq[k]) for k, d in enumerate(DOFS)},
        "_y0": y0, "_Phi": Phi, "_mult": mult,
    }


def branch(model, mu0, f_lo=1.01, f_hi=1.5, n=50, y_start=None, T_start=None, verbose=False):
    """Natural-parameter continuation of the periodic orbit in mu (secant predictor)."""
    out = []
    fs = np.linspace(f_lo, f_hi, n)
    hist = []
    prev_mult = None
    for f in fs:
        mu = f * mu0
        q_eq, _ = model.equilibrium(mu=mu)
        if len(hist) >= 2:
            (m1, y1, T1), (m2, y2, T2) = hist[-2], hist[-1]
            s = (mu - m2) / (m2 - m1)
            yg, Tg = y2 + s * (y2 - y1), T2 + s * (T2 - T1)
        elif len(hist) == 1:
            yg, Tg = hist[-1][1], hist[-1][2]
        else:
            yg, Tg = y_start, T_start
        yg = yg.copy(); yg[NDOF + IDX["phis"]] = 0.0
        y0, T, Phi, info = shoot(model, mu, yg, Tg, verbose=verbose)
        if info.get("failed"):
            out.append({"mu_factor": float(f), "mu": float(mu), "status": "NotConverged",
                        "residual": info["residual"]})
            break
        r = orbit_result(model, mu, y0, T, Phi, info, q_eq)
        mult = r["_mult"]
        k1 = int(np.argmin(np.abs(mult - 1.0)))
        nt = np.delete(mult, k1)
        kmax = int(np.argmax(np.abs(nt)))
        row = {"mu_factor": float(f), "mu": float(mu), "status": "Converged",
               "frequency_hz": r["frequency_hz"],
               "half_peak_to_peak": r["half_peak_to_peak"],
               "max_nontrivial_modulus": float(np.abs(nt[kmax])),
               "dominant_multiplier": [float(np.real(nt[kmax])), float(np.imag(nt[kmax]))],
               "min_interpenetration_m": r["min_interpenetration_m"],
               "residual": r["residual"]}
        if prev_mult is not None and (prev_mult[0] < 1.0) != (row["max_nontrivial_modulus"] < 1.0):
            # the multiplier that is outside the unit circle on either side names the type
            z = nt[kmax] if row["max_nontrivial_modulus"] >= 1.0 else prev_mult[1]
            kind = ("fold (+1)" if abs(np.imag(z)) < 1e-6 and np.real(z) > 0 else
                    "period doubling (-1)" if abs(np.imag(z)) < 1e-6 else "Neimark-Sacker")
            m1, m2 = prev_mult[0], row["max_nontrivial_modulus"]
            fx = prev_mult[2] + (1.0 - m1) * (f - prev_mult[2]) / (m2 - m1)
            row["crossing"] = {"type": kind,
                               "direction": "loses stability" if m2 >= 1.0 else "regains stability",
                               "mu_factor_linear_interp": float(fx)}
        prev_mult = (row["max_nontrivial_modulus"], nt[kmax], f)
        out.append(row)
        hist.append((mu, y0, T))
        if verbose:
            print(f"  mu/mu0={f:.4f} f={row['frequency_hz']:.6f} Hz "
                  f"hp(xs)={row['half_peak_to_peak']['xs']:.4e} max|m|={row['max_nontrivial_modulus']:.6f}",
                  file=sys.stderr)
    return out


# --------------------------------------------------------------------------
# Self checks
# --------------------------------------------------------------------------

def selfcheck(model, seed=12345):
    rng = np.random.default_rng(seed)
    q = np.zeros(NDOF)
    q[IDX["xs"]] = 1.3e-4 + 2e-5 * rng.standard_normal()
    q[IDX["xr"]] = 1e-5 * rng.standard_normal()
    for d in ("ths", "thr", "pss", "psr"):
        q[IDX[d]] = 3e-4 * rng.standard_normal()
    for d in DOFS:
        if q[IDX[d]] == 0.0:
            q[IDX[d]] = 1e-5 * rng.standard_normal()
    mu = 0.3 + 0.4 * rng.random()
    p = model.p
    u = q[IDX["xs"]] - q[IDX["xr"]]
    a = q[IDX["ths"]] - q[IDX["thr"]]
    b = q[IDX["pss"]] - q[IDX["psr"]]

    def N(r, t):
        x = u - r * math.sin(t) * a - r * math.cos(t) * b
        return p["K1"] * x + p["K2"] * x * x + p["K3"] * x ** 3

    def quad(fun):
        v, e = integrate.dblquad(lambda r, t: fun(r, t) * r, 0.0, 2 * math.pi,
                                 p["R_i"], p["R_o"], epsabs=0, epsrel=1e-13)
        return v

    FX = quad(N)
    S = quad(lambda r, t: N(r, t) * r * math.sin(t))
    Cc = quad(lambda r, t: N(r, t) * r * math.cos(t))
    G = quad(lambda r, t: N(r, t) * r)
    Qq = np.zeros(NDOF)
    Qq[IDX["xs"]] = -FX; Qq[IDX["xr"]] = FX
    Qq[IDX["ths"]] = S; Qq[IDX["thr"]] = -S
    Qq[IDX["pss"]] = Cc; Qq[IDX["psr"]] = -Cc
    Qq[IDX["phis"]] = mu * G
    Qc = model.contact_forces(q, mu)
    rel_force = float(np.max(np.abs(Qc - Qq)) / np.max(np.abs(Qq)))
    per = {n: float(abs(x - y) / abs(y)) for n, x, y in
           (("F_X", model.contact_resultants(u, a, b)[0], FX),
            ("int N r sin", model.contact_resultants(u, a, b)[1], S),
            ("int N r cos", model.contact_resultants(u, a, b)[2], Cc),
            ("int N r", model.contact_resultants(u, a, b)[3], G))}
    # virtual work check: Q_j = -d/dq_j of the potential int (K1 x^2/2 + ...) ... use
    # independent check: Jacobian vs central finite differences
    J = model.contact_jacobian(q, mu)
    Jfd = np.zeros_like(J)
    for j in range(NDOF):
        h = 1e-7 * max(abs(q[j]), 1e-4)
        e = np.zeros(NDOF); e[j] = h
        Jfd[:, j] = (model.contact_forces(q + e, mu) - model.contact_forces(q - e, mu)) / (2 * h)
    rel_jac = float(np.max(np.abs(J - Jfd)) / np.max(np.abs(J)))
    # fast rhs vs plain rhs
    y = np.concatenate([q, 1e-2 * rng.standard_normal(NDOF)])
    f1 = model.make_rhs(mu)(0.0, y)
    f2 = model.rhs_full(y, mu)
    rel_rhs = float(np.max(np.abs(f1 - f2)) / np.max(np.abs(f2)))
    # state jacobian vs fd of the fast rhs
    Js = model.state_jacobian(y, mu)
    Jsfd = np.zeros_like(Js)
    f = model.make_rhs(mu)
    for j in range(NSTATE):
        h = 1e-7 * max(abs(y[j]), 1e-4)
        e = np.zeros(NSTATE); e[j] = h
        Jsfd[:, j] = (f(0, y + e) - f(0, y - e)) / (2 * h)
    rel_sjac = float(np.max(np.abs(Js - Jsfd)) / np.max(np.abs(Js)))
    # equilibrium
    q10, info = model.equilibrium(mu=0.0)
    return {
        "state_seed": seed, "mu": mu,
        "contact_vs_dblquad_max_rel": rel_force,
        "contact_vs_dblquad_per_resultant": per,
        "jacobian_vs_fd_max_rel": rel_jac,
        "fast_rhs_vs_plain_max_rel": rel_rhs,
        "state_jacobian_vs_fd_max_rel": rel_sjac,
        "F_hyd_N": float(model.F[IDX["xs"]]),
        "gap_xs_minus_xr_mu0": float(q10[IDX["xs"]] - q10[IDX["xr"]]),
        "equilibrium_info": info,
        "pass": bool(rel_force < 1e-10 and rel_jac < 1e-6 and rel_rhs < 1e-12 and rel_sjac < 1e-6),
    }


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------

def _clean(d):
    if isinstance(d, dict):
        return {k: _clean(v) for k, v in d.items() if not k.startswith("_")}
    if isinstance(d, list):
        return [_clean(v) for v in d]
    return d


def _parse_sets(sets):
    out = {}
    for s in sets or []:
        if "=" not in s:
            raise SystemExit(f"--set expects name=value, got {s!r}")
        k, v = s.split("=", 1)
        k = k.strip()
        if k not in DEFAULT_PARAMS:
            raise SystemExit(f"--set: unknown parameter {k!r}; known: {', '.join(sorted(DEFAULT_PARAMS))}")
        out[k] = float(v)
    return out


def _fmt(x):
    return f"{x:.10g}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)

    def common(sp):
        sp.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="override a docs/model.md parameter (repeatable)")
        sp.add_argument("--P", type=float, help="hydraulic pressure in Pa (same as --set P=...)")
        sp.add_argument("--json", action="store_true", help="print JSON")
        sp.add_argument("--verbose", action="store_true")

    sp = sub.add_parser("hopf", help="equilibrium + Hopf point")
    common(sp)
    sp.add_argument("--param", default="mu", help="parameter to vary (default mu)")
    sp.add_argument("--lo", type=float, default=None)
    sp.add_argument("--hi", type=float, default=None)
    sp.add_argument("--nscan", type=int, default=41)

    for name in ("simulate", "orbit", "branch"):
        sp = sub.add_parser(name)
        common(sp)
        sp.add_argument("--mu", type=float, default=None, help="friction coefficient (overrides --mu-factor)")
        sp.add_argument("--mu-factor", type=float, default=1.1, help="mu = factor * mu0 (default 1.1)")
        sp.add_argument("--t-end", type=float, default=14.0)
        sp.add_argument("--rtol", type=float, default=1e-8)
        sp.add_argument("--atol", type=float, default=1e-12)
        sp.add_argument("--perturbation", type=float, default=1e-6,
                        help="max displacement of the initial perturbation along Re(phi)")
        if name == "branch":
            sp.add_argument("--from", dest="f_lo", type=float, default=1.01)
            sp.add_argument("--to", dest="f_hi", type=float, default=1.5)
            sp.add_argument("--n", type=int, default=50)
        if name != "simulate":
            sp.add_argument("--shoot-tol", type=float, default=1e-10)

    sp = sub.add_parser("selfcheck", help="dblquad and finite-difference checks")
    common(sp)

    args = ap.parse_args(argv)
    params = _parse_sets(args.set)
    if args.P is not None:
        params["P"] = args.P
    model = BrakeModel(params)

    if args.cmd == "selfcheck":
        res = selfcheck(model)
        if args.json:
            print(json.dumps(_clean(res), indent=2))
        else:
            for k, v in res.items():
                print(f"{k}: {v}")
        return 0 if res["pass"] else 1

    if args.cmd == "hopf":
        lo = args.lo if args.lo is not None else (0.0 if args.param == "mu" else 0.0)
        hi = args.hi if args.hi is not None else (1.0 if args.param == "mu" else 2 * DEFAULT_PARAMS.get(args.param, 1.0))
        res = find_hopf(model, args.param, lo, hi, args.nscan)
        if args.param == "mu" and res["status"] == "Converged":
            res["mu0"] = res["critical_value"]
        if args.json:
            print(json.dumps(_clean(res), indent=2))
        else:
            if res["status"] != "Converged":
                print(res["message"]); return 2
            print(f"Hopf in {args.param}: {_fmt(res['critical_value'])}, "
                  f"f = {_fmt(res['frequency_hz'])} Hz, omega = {_fmt(res['omega_rad_s'])} rad/s, "
                  f"dsigma/dp = {res['dsigma_dp']:.4g}, margin = {res['margin_nearest_other']:.4g}, "
                  f"xs-xr = {res['gap_xs_minus_xr']:.6e} m")
        return 0 if res["status"] == "Converged" else 2

    # mu for simulate / orbit / branch
    h = find_hopf(model, "mu", 0.0, 1.0, 41)
    if h["status"] != "Converged" and args.mu is None:
        raise SystemExit("no Hopf point in mu in [0, 1]: give --mu")
    mu0 = h.get("critical_value")
    if args.mu is None and "mu" in params:
        args.mu = params["mu"]
    mu = args.mu if args.mu is not None else args.mu_factor * mu0

    if args.cmd == "simulate":
        res = simulate(model, mu, t_end=args.t_end, rtol=args.rtol, atol=args.atol,
                       perturbation=args.perturbation)
        res["mu0"] = mu0
        if args.json:
            print(json.dumps(_clean(res), indent=2))
        else:
            print(f"mu = {_fmt(mu)} (mu0 = {_fmt(mu0)}), f = {_fmt(res['frequency_hz'])} Hz, "
                  f"settled = {res['settled']} (change {res['relative_change_last_windows']}), "
                  f"wall {res['wall_s']:.3f} s (cpu {res['cpu_s']:.3f} s), nfev {res['nfev']}")
            for d in DOFS:
                print(f"  {d:5s} half p2p {res['half_peak_to_peak'][d]: .6e}  mean {res['mean_offset'][d]: .6e}")
        return 0

    # orbit / branch: settle by integration first
    q_eq, _ = model.equilibrium(mu=mu)
    sim = simulate(model, mu, t_end=args.t_end, rtol=args.rtol, atol=args.atol,
                   perturbation=args.perturbation, q_eq=q_eq)
    y0, T, Phi, info = orbit_from_simulation(model, mu, sim, verbose=args.verbose, tol=args.shoot_tol)
    if args.cmd == "orbit":
        res = orbit_result(model, mu, y0, T, Phi, info, q_eq)
        res["mu0"] = mu0
        res["status"] = "NotConverged" if info.get("failed") else "Converged"
        res["simulation_half_peak_to_peak"] = sim["half_peak_to_peak"]
        res["simulation_settled"] = sim["settled"]
        if args.json:
            print(json.dumps(_clean(res), indent=2))
        else:
            print(f"orbit [{res['status']}] at mu = {_fmt(mu)}: f = {_fmt(res['frequency_hz'])} Hz, residual {res['residual']:.2e}, "
                  f"trivial multiplier {res['trivial_multiplier']}, max other |m| {res['max_nontrivial_modulus']:.6f}")
            for d in DOFS:
                print(f"  {d:5s} half p2p {res['half_peak_to_peak'][d]: .8e}  mean {res['mean_offset'][d]: .6e}"
                      f"  (sim {sim['half_peak_to_peak'][d]: .6e})")
        return 0 if res["status"] == "Converged" else 3

    # continue from the orbit at the requested mu-factor down to f_lo, then up to f_hi
    down = branch(model, mu0, args.mu_factor if args.mu is None else mu / mu0, args.f_lo,
                  max(2, int(args.n * 0.2)), y_start=y0, T_start=T, verbose=args.verbose)
    up = branch(model, mu0, args.mu_factor if args.mu is None else mu / mu0, args.f_hi,
                max(2, int(args.n * 0.8)), y_start=y0, T_start=T, verbose=args.verbose)
    rows = sorted(down[1:] + up, key=lambda r: r["mu_factor"])
    # re-detect crossings on the merged, ordered branch (the downward leg runs backwards)
    crossings = []
    conv = [r for r in rows if r["status"] == "Converged"]
    for r0, r1 in zip(conv[:-1], conv[1:]):
        r1.pop("crossing", None)
    for r0, r1 in zip(conv[:-1], conv[1:]):
        m0, m1 = r0["max_nontrivial_modulus"], r1["max_nontrivial_modulus"]
        if (m0 < 1.0) != (m1 < 1.0):
            z = r1["dominant_multiplier"] if m1 >= 1.0 else r0["dominant_multiplier"]
            kind = ("fold (+1)" if abs(z[1]) < 1e-6 and z[0] > 0 else
                    "period doubling (-1)" if abs(z[1]) < 1e-6 else "Neimark-Sacker")
            fx = r0["mu_factor"] + (1.0 - m0) * (r1["mu_factor"] - r0["mu_factor"]) / (m1 - m0)
            c = {"type": kind, "direction": "loses stability" if m1 >= 1.0 else "regains stability",
                 "mu_factor_linear_interp": float(fx)}
            r1["crossing"] = c
            crossings.append(c)
    contact_loss = None
    for r0, r1 in zip(conv[:-1], conv[1:]):
        if r0["min_interpenetration_m"] > 0 >= r1["min_interpenetration_m"]:
            x0, x1 = r0["min_interpenetration_m"], r1["min_interpenetration_m"]
            contact_loss = float(r0["mu_factor"] + x0 * (r1["mu_factor"] - r0["mu_factor"]) / (x0 - x1))
            break
    res = {"mu0": mu0, "points": rows, "crossings": crossings,
           "contact_loss_mu_factor_linear_interp": contact_loss}
    if args.json:
        print(json.dumps(_clean(res), indent=2))
    else:
        for r in rows:
            if r["status"] != "Converged":
                print(f"mu/mu0 = {r['mu_factor']:.4f}: not converged"); continue
            print(f"mu/mu0 = {r['mu_factor']:.4f} f = {r['frequency_hz']:.6f} Hz hp(xs) = "
                  f"{r['half_peak_to_peak']['xs']:.6e} hp(phis) = {r['half_peak_to_peak']['phis']:.6e} "
                  f"max|m| = {r['max_nontrivial_modulus']:.6f} min x = {r['min_interpenetration_m']:.3e} "
                  f"{r.get('crossing', '')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
