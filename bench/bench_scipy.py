#!/usr/bin/python3
"""The converged-case benchmark with scipy.integrate.solve_ivp (bench/README.md).

    /usr/bin/python3 bench/bench_scipy.py --fpeg-rate "$(build-bench/bench/bench_speed --cases-per-second 1000)"

Same otto cases as bench_speed (the design4d spread walked with stride 7919,
first cases that fpeg runs to status ok; fpeg's reference answers come from
`bench_speed`-equivalent settings via `fpeg run --json` when --fpeg is given,
else the check against fpeg is skipped).  Per half cycle one solve_ivp call
with a terminal event at v = 0 (direction set by the travel), the firing
coefficient switched at the event, the same stopping rule as the engine:
rtol 1e-10 on period and both turning points over 2 consecutive cycles.
"""
import argparse
import json
import math
import statistics
import subprocess
import time

import numpy as np
from scipy.integrate import solve_ivp

R_AIR = 287.05
GRID_N = 21609


def design_case(i):
    g = (i * 7919) % GRID_N
    il, im, is_, ip = g % 7, (g // 7) % 7, (g // 49) % 21, g // 1029
    return dict(p_intake=1e5 + 1e5 * ip / 20.0, stroke=0.030 + 0.010 * is_ / 20.0,
                mass=3.0 + 5.0 * im / 6.0, load=200.0 + 600.0 * il / 6.0)


def resolve(c):  # noqa: D401
    """MODEL.md defaults and derived quantities for the otto model."""
    bore, gam, T0, afr, lhv, eta = 0.0525, 1.3, 298.15, 14.7, 44e6, 0.5
    ls, p0 = c["stroke"], c["p_intake"]
    area = math.pi * bore ** 2 / 4
    m_air = p0 * area * ls / (R_AIR * T0)
    return dict(ls=ls, area=area, gam=gam, p0=p0, m=c["mass"], cmag=c["load"],
                q=eta * lhv * m_air / afr)


def fire_coef(s, x, side):
    lt = s["ls"] - x if side > 0 else s["ls"] + x
    return (s["gam"] - 1) * s["q"] * lt ** (s["gam"] - 1) / (s["area"] * s["ls"] ** s["gam"])


def scipy_case(c, x0, rtol_ode, atol_ode, rtol=1e-10, max_cycles=1000, method="DOP853"):
    s = resolve(c)
    ls, A, gam, p0, m, cm = s["ls"], s["area"], s["gam"], s["p0"], s["m"], s["cmag"]
    st = {"cl": 0.0, "cr": fire_coef(s, x0, +1)}

    def rhs(t, y):
        x, v = y[0], y[1]
        pl = (ls / (ls + x)) ** gam * (p0 + st["cl"])
        pr = (ls / (ls - x)) ** gam * (p0 + st["cr"])
        return [v, (A * (pl - pr) - cm * v) / m, cm * v * v]

    y = np.array([x0, 0.0, 0.0])
    t = 0.0
    a0 = rhs(0.0, y)[1]
    direction = -1 if a0 < 0 else 1
    t_start, el_start, xl = 0.0, 0.0, math.nan
    prev = None
    segment = stable = cycles = 0
    while cycles < max_cycles:
        def ev(t_, y_):
            return y_[1]
        ev.terminal = True
        ev.direction = -direction  # v leaves the direction of travel
        sol = solve_ivp(rhs, (t, t + 10.0), y, method=method, rtol=rtol_ode,
                        atol=atol_ode, events=ev)
        if sol.status != 1:
            return None
        t = float(sol.t_events[0][0])
        y = np.array(sol.y_events[0][0])
        y[1] = 0.0
        side = direction
        if side < 0:
            xl = y[0]
        else:
            xr, period = y[0], t - t_start
            cycles += 1
            segment += 1
            if (segment >= 2 and abs(period - prev[0]) <= rtol * period
                    and abs(xr - prev[1]) <= rtol * ls and abs(xl - prev[2]) <= rtol * ls):
                stable += 1
            else:
                stable = 0
            prev = (period, xr, xl)
            if stable >= 2:
                return dict(f=1 / period, power=(y[2] - el_start) / period, cycles=cycles)
            t_start, el_start = t, y[2]
        coef = fire_coef(s, y[0], side)
        if side > 0:
            st["cr"], st["cl"] = coef, 0.0
        else:
            st["cl"], st["cr"] = coef, 0.0
        direction = -side
    return None


def fpeg_answer(fpeg, c, extra=()):
    cmd = [fpeg, "run", "--json", "--model", "otto", "-s", "eta_comb=0.5",
           "-s", f"p_intake={c['p_intake']!r}", "-s", f"stroke={c['stroke']!r}",
           "-s", f"mass={c['mass']!r}", "-s", f"load={c['load']!r}", *extra]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        return None
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=10)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--fpeg-rate", type=float, default=None,
                    help="fpeg converged cases/s measured in the same shell run")
    ap.add_argument("--fpeg", default="build-bench/fpeg",
                    help="fpeg binary: picks the ok cases and gives the answers to match")
    ap.add_argument("--rtol-ode", type=float, default=1e-8)
    ap.add_argument("--method", default="DOP853")
    a = ap.parse_args()
    # Cases and fpeg's answers (`fpeg run --json`, default settings); x0 is
    # fpeg's default, stroke - clearance with the default clearance 2.7 mm.
    cases, refs = [], []
    i = 0
    while len(cases) < a.cases:
        c = design_case(i)
        i += 1
        r = fpeg_answer(a.fpeg, c)
        if r is None or r.get("status") != "ok":
            continue
        cases.append(c)
        refs.append(r)
    times, worst, cyc = [], 0.0, 0
    for _ in range(a.reps):
        t0 = time.perf_counter()
        ans = [scipy_case(c, c["stroke"] - 0.0027, a.rtol_ode, a.rtol_ode * c["stroke"], method=a.method)
               for c, r in zip(cases, refs)]
        times.append(time.perf_counter() - t0)
    for s_, r in zip(ans, refs):
        if s_ is None:
            worst = math.inf
            continue
        cyc += s_["cycles"]
        worst = max(worst, abs(s_["f"] / r["f"] - 1), abs(s_["power"] / r["power"] - 1))
    rate = len(cases) / statistics.median(times)
    print(f"| scipy solve_ivp {a.method}, rtol {a.rtol_ode:g}, atol {a.rtol_ode:g}*Ls | "
          f"{len(cases)} | {rate:.4g} | {cyc / len(cases):.1f} | "
          + (f"{a.fpeg_rate / rate:.0f}" if a.fpeg_rate else "-")
          + f" | {worst:.1e} |")


if __name__ == "__main__":
    main()
