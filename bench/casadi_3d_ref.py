#!/usr/bin/env python3
"""An independent reference for the 3-D bearing reach (docs/moving-lander.md): the spec's 3-D lander
in the bearing's frame, written here in CasADi, on a uniform Hermite-Simpson mesh (separated form:
midpoint states and controls are variables), free final time, Ipopt + MUMPS. It follows the approach
of shared/anchors/casadi_ref.py (the planar peer) and shares no code with lunarsite.

State [x', y', h, vx', vy', vh, m, alpha, beta, q_alpha, q_beta]; controls (absolute attitude fuel)
[T_D, Ta+, Ta-, Tb+, Tb-]; thrust axis b = (sin a cos b, sin b, cos a cos b);
v' = T_D/m b - g e_h, mdot = -(T_D + A)/(Isp g), A = Ta+ + Ta- + Tb+ + Tb-,
alpha' = q_alpha, beta' = q_beta, q_alpha' = (Ta+ - Ta-) L / Izz, q_beta' = (Tb+ - Tb-) L / Izz;
tilt cone cos a cos b >= cos 20 deg at nodes and midpoints; |q| <= 10 deg/s; m >= 100 kg.
Start x' = y' = 0, h = 20 km, the velocity (along, cross, up) given, m = 400 kg, upright, no rate;
end h = 0, v = 0, y' = 0, upright, no rate. Maximise x'(tf).

usage: casadi_3d_ref.py --along VA --cross VC [--up VU] [--N 200] [--guess CSV] [--mesh FILE]   -> one JSON line
--mesh solves on the given nodes (fractions of tf) instead of N uniform intervals: the same mesh as another
solver, transcribed independently (midpoint controls free here).
--guess starts Ipopt from a trajectory (rows t, 11 states, 5 controls: bench_bearing --csv) interpolated onto the
mesh, instead of the built-in guess: does this model, on this mesh, keep or leave another solver's optimum?
"""
import argparse
import json
import time

import casadi as ca
import numpy as np

DEG = np.pi / 180
M0, H0, MMIN, TDMAX, TATT, IZZ, L, G, ISP = 400.0, 20e3, 100.0, 1000.0, 50.0, 150.0, 1.0, 1.62, 200.0
CONE, QMAX = 20 * DEG, 10 * DEG
NX, NU = 11, 5
XS = np.array([1e4, 1e3, 1e4, 1e2, 1e1, 1e2, 1e2, 1.0, 1.0, 0.1, 0.1])
US = np.array([TDMAX, TATT, TATT, TATT, TATT])
TS = 100.0


def solve(N, along, cross, up, x_guess, guess=None, mesh=None, objective="range"):
    xs, us, tfs = ca.SX.sym("xs", NX), ca.SX.sym("us", NU), ca.SX.sym("tfs")
    X, U = xs * XS, us * US
    vx, vy, vh, m, a, b, qa, qb = X[3], X[4], X[5], X[6], X[7], X[8], X[9], X[10]
    td = U[0]
    bx, by, bh = ca.sin(a) * ca.cos(b), ca.sin(b), ca.cos(a) * ca.cos(b)
    f = ca.vertcat(vx, vy, vh, td * bx / m, td * by / m, td * bh / m - G,
                   -(td + U[1] + U[2] + U[3] + U[4]) / (ISP * G), qa, qb,
                   (U[1] - U[2]) * L / IZZ, (U[3] - U[4]) * L / IZZ)
    F = ca.Function("F", [xs, us, tfs], [(tfs * TS) * f / XS])
    cone = ca.Function("cone", [xs], [ca.cos(X[7]) * ca.cos(X[8])])
    nb = NX + NU
    w = ca.SX.sym("w", (2 * N + 1) * nb + 1)
    tf = w[-1]
    blk = lambda j: (w[j * nb:j * nb + NX], w[j * nb + NX:(j + 1) * nb])
    g, lbg, ubg = [], [], []
    # Node fractions of tf: uniform, or a given mesh (--mesh); the midpoints halfway.
    s_nodes = np.linspace(0, 1, N + 1) if mesh is None else mesh
    for k in range(N):
        h = s_nodes[k + 1] - s_nodes[k]
        (x0, u0), (xm, um), (x1, u1) = blk(2 * k), blk(2 * k + 1), blk(2 * k + 2)
        f0, fm, f1 = F(x0, u0, tf), F(xm, um, tf), F(x1, u1, tf)
        g += [x1 - x0 - h / 6 * (f0 + 4 * fm + f1), xm - 0.5 * (x0 + x1) - h / 8 * (f0 - f1)]
        lbg += [0.0] * 2 * NX
        ubg += [0.0] * 2 * NX
    for j in range(2 * N + 1):
        g.append(cone(blk(j)[0]))
        lbg.append(np.cos(CONE))
        ubg.append(np.inf)
    # objective "fuel": the most mass left at touchdown, with the fuel limit lifted (m >= 1 kg), landing
    # anywhere on the bearing's line (x' free): a soft landing on the ray's line exists with the vehicle's
    # fuel exactly when this optimum leaves m(tf) >= m_min.
    mlo = MMIN if objective == "range" else 1.0
    xlo = np.array([-np.inf, -np.inf, 0, -np.inf, -np.inf, -np.inf, mlo, -np.pi / 2, -np.pi / 2, -QMAX, -QMAX]) / XS
    xhi = np.array([np.inf, np.inf, np.inf, np.inf, np.inf, np.inf, M0, np.pi / 2, np.pi / 2, QMAX, QMAX]) / XS
    lbw = np.concatenate([np.tile(np.concatenate([xlo, np.zeros(NU)]), 2 * N + 1), [1.0 / TS]])
    ubw = np.concatenate([np.tile(np.concatenate([xhi, np.ones(NU)]), 2 * N + 1), [2000.0 / TS]])
    start = np.array([0, 0, H0, along, cross, up, M0, 0, 0, 0, 0]) / XS
    lbw[:NX] = ubw[:NX] = start
    o = 2 * N * nb
    for i in (1, 2, 3, 4, 5, 7, 8, 9, 10):  # y', h, the velocities, the attitude and its rates
        lbw[o + i] = ubw[o + i] = 0.0
    s = np.empty(2 * N + 1)
    s[0::2], s[1::2] = s_nodes, 0.5 * (s_nodes[:-1] + s_nodes[1:])
    tg = 260.0
    Xg = np.zeros((2 * N + 1, NX))
    Xg[:, 0], Xg[:, 2] = x_guess * s, H0 * (1 - s)
    Xg[:, 3], Xg[:, 5], Xg[:, 6] = 1.5 * x_guess / tg * np.sin(np.pi * s), -H0 / tg, M0 - (M0 - 1.2 * MMIN) * s
    Ug = np.tile(np.array([600.0, 1.0, 1.0, 1.0, 1.0]), (2 * N + 1, 1))
    if guess is not None:
        tg = guess[-1, 0]
        tt = s * tg
        Xg = np.column_stack([np.interp(tt, guess[:, 0], guess[:, 1 + i]) for i in range(NX)])
        Ug = np.column_stack([np.interp(tt, guess[:, 0], guess[:, 1 + NX + i]) for i in range(NU)])
        Xg[0] = start * XS
    w0 = np.concatenate([np.hstack([Xg / XS, Ug / US]).ravel(), [tg / TS]])
    gv = ca.vertcat(*g)
    opts = {"ipopt.tol": 1e-8, "ipopt.max_iter": 3000, "ipopt.print_level": 0, "print_time": False,
            "ipopt.sb": "yes", "ipopt.linear_solver": "mumps"}
    start_report = {}
    if guess is not None:
        # How feasible the guess is for this NLP, before Ipopt moves it: the largest violation of the
        # defects (scaled states), of the cone rows and of the variable bounds.
        gval = np.asarray(ca.Function("g", [w], [gv])(w0)).ravel()
        nd = 2 * NX * N
        start_report = {"start_r_km": float(w0[2 * N * nb] * XS[0] / 1e3),
                        "start_defect": float(np.abs(gval[:nd]).max()),
                        "start_cone_violation": float(max(0.0, (np.cos(CONE) - gval[nd:]).max())),
                        "start_bound_violation": float(max(0.0, (lbw - w0).max(), (w0 - ubw).max()))}
        # Barrier started small, so that Ipopt does not push the guess off its active bounds first.
        opts.update({"ipopt.mu_init": 1e-6, "ipopt.bound_push": 1e-8, "ipopt.bound_frac": 1e-8})
    fobj = -blk(2 * N)[0][0] if objective == "range" else -blk(2 * N)[0][6]
    solver = ca.nlpsol("s", "ipopt", {"x": w, "f": fobj, "g": gv}, opts)
    t0 = time.perf_counter()
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
    st = solver.stats()
    wopt = np.asarray(sol["x"]).ravel()
    XN = wopt[2 * N * nb:2 * N * nb + NX] * XS
    return {"N": N, "r_km": float(XN[0] / 1e3), "tf_s": float(wopt[-1] * TS), "m_tf_kg": float(XN[6]),
            "iter": int(st["iter_count"]), "seconds": time.perf_counter() - t0, "status": st["return_status"],
            "success": bool(st["success"]), **start_report}


def main():
    global M0, MMIN, H0
    ap = argparse.ArgumentParser()
    ap.add_argument("--along", type=float, required=True, help="initial velocity along the bearing, m/s")
    ap.add_argument("--cross", type=float, required=True, help="initial velocity to its left, m/s")
    ap.add_argument("--up", type=float, default=0.0)
    ap.add_argument("--N", type=int, default=200)
    ap.add_argument("--m0", type=float, default=M0, help="start mass, kg")
    ap.add_argument("--mmin", type=float, default=MMIN, help="dry mass, kg")
    ap.add_argument("--h0", type=float, default=H0, help="start altitude, m")
    ap.add_argument("--objective", choices=["range", "fuel"], default="range",
                    help="range: maximise x'(tf); fuel: the most mass at touchdown on the line, fuel limit lifted")
    ap.add_argument("--x_guess", type=float, default=8e3)
    ap.add_argument("--guess", help="CSV trajectory to start from (bench_bearing --csv)")
    ap.add_argument("--mesh", help="node times as fractions of tf, one per line (bench_bearing --mesh); sets N")
    a = ap.parse_args()
    M0, MMIN, H0 = a.m0, a.mmin, a.h0
    guess = np.loadtxt(a.guess, delimiter=",") if a.guess else None
    mesh = np.loadtxt(a.mesh) if a.mesh else None
    N = a.N if mesh is None else len(mesh) - 1
    r = solve(N, a.along, a.cross, a.up, a.x_guess, guess, mesh, a.objective)
    r["objective"] = a.objective
    r["mesh"] = "uniform" if mesh is None else a.mesh
    print(json.dumps(r))


if __name__ == "__main__":
    main()
