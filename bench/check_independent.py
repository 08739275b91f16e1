#!/usr/bin/python3
"""Independent check of fpeg's otto, ideal and realgas limit cycles (MODEL.md).

    cmake --build build && /usr/bin/python3 bench/check_independent.py [--fpeg build/fpeg]
    /usr/bin/python3 bench/check_independent.py --markdown   # the table of bench/RESULTS.md

An implementation of the three models written from /work/shared/MODEL.md alone
(no code shared with the engine): scipy's solve_ivp, DOP853 at rtol 1e-12, one
call per half cycle ending at the terminal event v = 0, the firing rule of
MODEL.md (the cylinder that expands fires at its turning point and burns until
its BDC, where it is scavenged), otto's heat Q released at the actual TDC
volume, ideal's dp (Vc/V)^gamma term, realgas with the cylinder temperatures as
states, cp(T) of dry air from the NASA TM-4513 polynomials of N2, O2 and Ar
(u and s0 integrated piecewise from cp, so continuous at 1000 K), firing by
u(T+) = u(T-) + Q/m_g and scavenging onto the fresh-charge isentrope.  Cycles
are iterated plainly from fpeg's default start (rest at x0 = stroke - clearance,
the right cylinder firing) until a cycle repeats its right turning point to
1e-13 of the stroke, then one more cycle is measured.  Each case is compared
with `fpeg run --json` at fpeg's defaults: f, amplitude, power (the time mean
of c_mag v^2) and efficiency (power / (2 f Q)).  Exit status 1 when a steady
case differs by more than --tol (default 1e-7) in any of them.
"""
import argparse
import json
import math
import random
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

R_AIR = 287.05
RTOL_ODE = 1e-12

# NASA TM-4513 7-coefficient polynomials (cp/R = a1 + a2 T + ... + a5 T^4,
# a7 the entropy constant), 200-1000 K and 1000-6000 K, and dry air's mole
# fractions (MODEL.md).
NASA = {
    "N2": ([3.53100528e+00, -1.23660987e-04, -5.02999437e-07, 2.43530612e-09,
            -1.40881235e-12],
           [2.95257626e+00, 1.39690057e-03, -4.92631691e-07, 7.86010367e-11,
            -4.60755321e-15]),
    "O2": ([3.78245636e+00, -2.99673415e-03, 9.84730200e-06, -9.68129508e-09,
            3.24372836e-12],
           [3.66096083e+00, 6.56365523e-04, -1.41149485e-07, 2.05797658e-11,
            -1.29913248e-15]),
    "AR": ([2.5, 0.0, 0.0, 0.0, 0.0], [2.5, 0.0, 0.0, 0.0, 0.0]),
}
X_AIR = {"N2": 0.78112, "O2": 0.20954, "AR": 0.00934}
T_MID = 1000.0
AIR = [sum(X_AIR[s] * np.array(NASA[s][k]) for s in X_AIR) for k in (0, 1)]


def cp_r(T):
    a = AIR[0] if T < T_MID else AIR[1]
    return a[0] + T * (a[1] + T * (a[2] + T * (a[3] + T * a[4])))


def cv(T):
    return R_AIR * (cp_r(T) - 1.0)


def _int_cp(a, T0, T1):  # int cp/R dT
    F = lambda T: T * (a[0] + T * (a[1] / 2 + T * (a[2] / 3 + T * (a[3] / 4 + T * a[4] / 5))))
    return F(T1) - F(T0)


def _int_cp_over_T(a, T0, T1):  # int cp/(R T) dT
    F = lambda T: a[0] * math.log(T) + T * (a[1] + T * (a[2] / 2 + T * (a[3] / 3 + T * a[4] / 4)))
    return F(T1) - F(T0)


def _piecewise(fn, T):
    """int_{T_MID}^{T} with the range's coefficients: continuous at T_MID."""
    return fn(AIR[0] if T < T_MID else AIR[1], T_MID, T)


def u_air(T):  # J/kg, zero at T_MID
    return R_AIR * (_piecewise(_int_cp, T) - (T - T_MID))


def phi_air(T):  # s0(T) - R ln T, J/(kg K), zero at T_MID
    return R_AIR * (_piecewise(_int_cp_over_T, T) - math.log(T / T_MID))


def t_isentrope(target, V):
    """T with phi(T) + R ln V = target."""
    return brentq(lambda T: phi_air(T) + R_AIR * math.log(V) - target, 150.0, 7000.0,
                  xtol=1e-13, rtol=1e-15)


def setup(model, par):
    p = dict(bore=0.0525, stroke=0.035, clearance=0.0027, mass=5.0, load=395.0,
             p_intake=101325.0, T_intake=298.15, gamma=1.3, afr=14.7, lhv=44e6,
             eta_comb=1.0)
    p.update(par)
    A = math.pi * p["bore"] ** 2 / 4
    ls, lc = p["stroke"], p["clearance"]
    V0, Vc = A * ls, A * lc
    m_air = p["p_intake"] * V0 / (R_AIR * p["T_intake"])
    Q = p["eta_comb"] * p["lhv"] * m_air / p["afr"]
    return dict(p, model=model, A=A, ls=ls, V0=V0, Vc=Vc, m_g=m_air, Q=Q,
                dp=(p["gamma"] - 1) * Q / Vc, x0=p.get("x0", ls - lc),
                phi0=phi_air(p["T_intake"]) + R_AIR * math.log(V0))


def simulate(s, max_cycles=3000, ztol=1e-13):
    """The converged cycle of one case: dict(f, amplitude, power, efficiency,
    cycles) or dict(status=...)."""
    A, ls, m, c = s["A"], s["ls"], s["mass"], s["load"]
    g, p0, V0, Vc = s["gamma"], s["p_intake"], s["V0"], s["Vc"]
    model = s["model"]
    # per cylinder (0 left, 1 right): combustion coefficient (otto/ideal)
    burn = [0.0, 0.0]

    def vols(x):
        return A * (ls + x), A * (ls - x)

    def coef(V_t):
        if model == "ideal":
            return s["dp"] * Vc ** g
        return (g - 1) * s["Q"] * V_t ** (g - 1)

    if model == "realgas":
        mg = s["m_g"]

        def rhs(t, y):
            x, v, _e, Tl, Tr = y
            Vl, Vr = vols(x)
            pl, pr = mg * R_AIR * Tl / Vl, mg * R_AIR * Tr / Vr
            dVl, dVr = A * v, -A * v
            return [v, (A * (pl - pr) - c * v) / m, c * v * v,
                    -R_AIR * Tl * dVl / (Vl * cv(Tl)), -R_AIR * Tr * dVr / (Vr * cv(Tr))]
    else:
        def rhs(t, y):
            x, v = y[0], y[1]
            Vl, Vr = vols(x)
            pl = p0 * (V0 / Vl) ** g + burn[0] / Vl ** g
            pr = p0 * (V0 / Vr) ** g + burn[1] / Vr ** g
            return [v, (A * (pl - pr) - c * v) / m, c * v * v]

    def fire(y, side):
        """The cylinder at its TDC (side +1 right) fires, the other is scavenged."""
        x = y[0]
        Vl, Vr = vols(x)
        Vt, Vb = (Vr, Vl) if side > 0 else (Vl, Vr)
        it, ib = (1, 0) if side > 0 else (0, 1)
        if model == "realgas":
            T = list(y[3:5])
            T[ib] = t_isentrope(s["phi0"], Vb)
            Tc = t_isentrope(s["phi0"], Vt)  # compressed on the fresh isentrope
            T[it] = brentq(lambda Tp: u_air(Tp) - u_air(Tc) - s["Q"] / s["m_g"],
                           Tc, 7000.0, xtol=1e-13, rtol=1e-15)
            y[3], y[4] = T
        else:
            burn[ib] = 0.0
            burn[it] = coef(Vt)
        return y

    y = np.zeros(5 if model == "realgas" else 3)
    y[0] = s["x0"]
    if model == "realgas":
        y[3] = t_isentrope(s["phi0"], A * (ls + y[0]))
    y = fire(y, +1)
    t = 0.0
    scale = [ls, 1.0, 1.0, 300.0, 300.0][:len(y)]
    atol = [RTOL_ODE * 1e-3 * v for v in scale]
    direction = -1 if rhs(0, y)[1] < 0 else 1
    z_prev, t0, e0, xl, measure = y[0], 0.0, 0.0, math.nan, False
    for cycles in range(1, max_cycles + 1):
        for _half in range(2):
            ev = lambda t_, y_: y_[1]
            ev.terminal, ev.direction = True, -direction
            T_half = 10.0
            sol = solve_ivp(rhs, (t, t + T_half), y, method="DOP853", rtol=RTOL_ODE,
                            atol=atol, events=ev)
            if sol.status != 1:
                return dict(status="no turning point")
            t = float(sol.t_events[0][0])
            y = np.array(sol.y_events[0][0])
            y[1] = 0.0
            x = y[0]
            if ls - abs(x) < 1e-9 or not np.all(np.isfinite(y)):
                return dict(status="collision")
            if direction < 0:
                xl = x
            side = direction
            if side > 0:
                period = t - t0
                res = dict(f=1.0 / period, amplitude=0.5 * (x - xl),
                           power=(y[2] - e0) / period, gap=ls - max(x, -xl), cycles=cycles)
                res["efficiency"] = res["power"] / (2 * res["f"] * s["Q"])
                if measure:
                    return res
                if abs(x - z_prev) <= ztol * ls:
                    measure = True
                z_prev, t0, e0 = x, t, y[2]
            y = fire(y, side)
            direction = -side
    return dict(status="not_converged")


def fpeg_run(fpeg, model, par):
    cmd = [fpeg, "run", "--json", "--model", model]
    for k, v in par.items():
        cmd += ["--set", f"{k}={v!r}"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def cases():
    proto = []
    for model in ("otto", "ideal", "realgas"):
        proto.append(("prototype", model, dict(eta_comb=0.5)))
    proto.append(("eta 1, min_clearance 0", "otto", dict(eta_comb=1.0, min_clearance=0.0)))
    for load in (900.0, 1050.0, 1200.0):
        proto.append((f"heavy damping, load {load:g}", "otto", dict(eta_comb=1.0, load=load)))
    proto.append(("high intake", "otto", dict(p_intake=1.85e5, stroke=0.040, mass=3.83,
                                              load=300.0, eta_comb=0.5)))
    proto.append(("small amplitude", "ideal", dict(eta_comb=0.002, load=60.0)))
    proto.append(("bore 60 mm", "realgas", dict(bore=0.060, eta_comb=0.5)))
    proto.append(("near the fold", "ideal", dict(eta_comb=0.64)))
    proto.append(("heavy damping, mass 9", "ideal", dict(eta_comb=0.5, load=1200.0, mass=9.0)))
    proto.append(("eta 1, min_clearance 0", "realgas", dict(eta_comb=1.0, min_clearance=0.0)))
    rng = random.Random(20261216)
    for i in range(6):
        par = dict(p_intake=round(rng.uniform(1e5, 2e5), 1),
                   stroke=round(rng.uniform(0.030, 0.040), 6),
                   mass=round(rng.uniform(3.0, 8.0), 4),
                   load=round(rng.uniform(200.0, 800.0), 2), eta_comb=0.5)
        proto.append((f"design4d random {i + 1}", ("otto", "realgas", "ideal")[i % 3], par))
    return proto


KEYS = ("f", "amplitude", "power", "efficiency")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fpeg", default="build/fpeg")
    ap.add_argument("--tol", type=float, default=1e-7)
    ap.add_argument("--markdown", action="store_true", help="print the markdown table")
    a = ap.parse_args()
    worst, bad = 0.0, []
    rows = []
    for name, model, par in cases():
        t0 = time.perf_counter()
        ref = fpeg_run(a.fpeg, model, par)
        mine = simulate(setup(model, par))
        dt = time.perf_counter() - t0
        if "status" in mine or ref["status"] != "ok":
            rows.append((name, model, par, ref["status"], mine.get("status", "ok"), None, dt))
            if ref["status"] == "ok" or "status" not in mine:
                bad.append(name)
            continue
        rel = {k: abs(ref[k] / mine[k] - 1.0) for k in KEYS}
        worst = max(worst, *rel.values())
        if max(rel.values()) > a.tol:
            bad.append(name)
        rows.append((name, model, par, ref["status"], "ok", (rel, ref, mine), dt))
    if a.markdown:
        print("| case | model | parameters | fpeg cycles | f | amplitude | power | efficiency |")
        print("|---|---|---|---|---|---|---|---|")
    for name, model, par, st_f, st_m, d, dt in rows:
        ps = ", ".join(f"{k} {v:g}" for k, v in par.items())
        if d is None:
            line = (f"| {name} | {model} | {ps} | fpeg {st_f}, check {st_m} | | | | |"
                    if a.markdown else f"{name:28s} {model:8s} fpeg {st_f} check {st_m}")
        else:
            rel, ref, mine = d
            if a.markdown:
                line = (f"| {name} | {model} | {ps} | {ref['cycles']:g} | "
                        + " | ".join(f"{rel[k]:.1e}" for k in KEYS) + " |")
            else:
                line = (f"{name:28s} {model:8s} f {mine['f']:.10g} amp {mine['amplitude']:.10g} "
                        f"P {mine['power']:.10g} eta {mine['efficiency']:.10g} | "
                        + " ".join(f"{k} {rel[k]:.1e}" for k in KEYS)
                        + f" | cyc fpeg {ref['cycles']:g} check {mine['cycles']} ({dt:.1f} s)")
        print(line, flush=True)
    print(f"worst relative difference {worst:.2e}; over {a.tol:g}: {', '.join(bad) or 'none'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
