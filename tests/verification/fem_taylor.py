#!/usr/bin/python3
"""Independent 2D axisymmetric Lagrangian finite-element reference for the copper Taylor bar.

A reference generator (like fem_plate_period.py), not a CI test: it does not import or call Spall.  Only the
material model is taken from Spall's definitions (share/materials/copper.opts, src/eos/impls/mie_gruneisen.c,
src/strength/impls/johnson_cook.c, src/strength/jaumann.c, src/strength/interface.c); the numerics are a
separate, standard hydrocode scheme.

Problem
-------
  OFHC copper bar D0 = 7.62 mm, L0 = 25.4 mm, initial velocity -v (v = 190 and 130 m/s) onto a rigid wall at
  z = 0, run to t = 80 us (Johnson & Cook 1983, Proc. 7th Int. Symp. Ballistics, 541; the bar of
  examples/taylor_bar/taylor_axi.opts).

Material (as Spall defines it)
------------------------------
  Mie-Grueneisen, linear Us-up Hugoniot, eta = 1 - rho0/rho, rho0 8930, c0 3940, s 1.489, Gamma0 2.02:
    eta > 0: p = rho0 c0^2 eta/(1 - s eta)^2 (1 - Gamma0 eta/2) + Gamma0 rho0 e
    eta < 0: p = rho0 c0^2 eta + Gamma0 rho0 e
  (e the specific internal energy: all the work done on the zone, elastic, plastic, viscous).
  Johnson-Cook: Y = (A + B eps_p^n) R Th, A 90 MPa, B 292 MPa, n 0.31, C 0.025, m 1.09, G 46 GPa;
    R = 1 + C ln(epsdot/epsdot0) for epsdot > epsdot0 = 1/s, else 1 (no softening below the reference rate);
    T = T_room + e/c_v (T_room 294 K, c_v 383 J/kg/K), T* = (T - T_room)/(T_melt - T_room), T_melt 1356 K,
    Th = 1 for T* <= 0, 0 for T* >= 1, else 1 - T*^m.
  Plastic strain rate (--rate):
    consistent (default): the increment d of the step solves J - 3 G d = Y(eps_p + d, d/dt, T) with J the trial
      von Mises stress and T from e at the start of the step (Simo & Hughes 1998, Computational Inelasticity,
      sec. 3.3/3.7): the rate of the step itself, converged in dt.  Solved by a bracketed Newton iteration
      (f(d) is strictly decreasing; bracket [0, (J - Y(eps_p, 0, T))/(3G)]) to 1e-13 of the bracket.
    plastic: Y uses the plastic strain rate of the previous step (the lagged scheme, for comparison).

Scheme
------
  Explicit Lagrangian, staggered in space and time (Wilkins 1964, "Calculation of elastic-plastic flow",
  Methods Comput. Phys. 3, 211; the Taylor impacts of Wilkins & Guinan 1973, J. Appl. Phys. 44, 1200):
  * quadrilateral zones in (r, z), nodal velocities at half steps, zone stresses at whole steps (central
    difference / leapfrog with a variable step);
  * the axisymmetric 4-node element with one-point (centroid) integration and the mean-gradient operator
    b = (1/2A) [y2-y4, ...] (Flanagan & Belytschko 1981, Int. J. Numer. Meth. Eng. 17, 679), volume weighted
    (the Galerkin form; forces per radian): f_a = -V (b_a . sigma + sigma_tt/(4 rbar) e_r), V = int r dA
    exactly, rbar = mean nodal r, d_tt = vbar_r / rbar; lumped masses m_a = sum m_zone/4;
  * strain rates at the half-step geometry; Jaumann rate of the deviatoric stress (rotation w = (dvr/dz -
    dvz/dr)/2); radial return as above;
  * artificial viscosity in compression only, q = rho l (Q1^2 l tr(d)^2 - Q2 c tr(d)), Q1 1.5, Q2 0.06,
    l = sqrt(A) (the LS-DYNA default constants);
  * Flanagan-Belytschko viscous hourglass control, f_a = -(k/4) rho c (V/sqrt(A)) q gamma_a with
    gamma = h - (h.x) b_x - (h.y) b_y, h = (1, -1, 1, -1), k = 0.1; its work goes into e;
  * energy: m (e1 - e0) = dt V (S_avg:d - (p_avg + q) tr d) + hourglass work, with p1 = p(rho1, e1) solved
    exactly (the EOS is linear in e): the discrete energy balance is exact up to the O(dt^2) of the leapfrog;
  * time step dt = CFL min l_z/(c_L + 2 Q1^2 l_z |tr d|), l_z = A/(longest diagonal), c_L^2 = c^2 + 4G/(3 rho),
    growth <= 10 % per step; CFL 0.5 by default (--cfl);
  * rigid wall z = 0 applied to every node (so that a side surface folding onto the wall is held too):
    a node whose predicted position is below 0 is put on the wall (normal impulse dv_n >= 0, unilateral: it can
    lift off); tangential: frictionless (mu = 0), sticking (v_r = 0 while in contact) or Coulomb (the
    tangential impulse limited to mu dv_n, mu = 0.3).  The kinetic energy the wall removes (the first-step
    stop of the wall nodes, friction, contact of later nodes) is booked as "wall".
  Axis nodes: v_r = 0.

Measurement (equivalent of examples/taylor_bar/measure.py)
----------------------------------------------------------
  Spall measures particle centres plus half a lattice cell: Lf = max z - min z + dz, i.e. the extent of the
  material along z, and Df = 2 (max r over the "impact face" + dx/2), the face being the particles whose centres
  lie within dx of the lowest centre (at N = 32: dx = 0.238 mm, dz = L0/107 = 0.237 mm < dx, so it holds the two
  lowest layers of the initial lattice).  The lowest centre sits about dz/2 above the material's bottom, so the
  face covers the material up to about dz/2 + dx = 0.357 mm above it.  The FE nodes lie on the material surface:
    Lf = max z - min z over all nodes (no correction);
    Df = 2 max r over the nodes with z < min z + dz32/2 + dx32 (0.357 mm) [primary, the equivalent of Spall's];
    Df_dz = the same within dz32 = 0.237 mm, and Df_face = 2 max r of the nodes on the wall (z < min z + 1e-9 m),
    printed for information (they differ where the rim of the footprint lifts off the wall).
  All at t = 80 us, when the bar has left the wall (min z > 0) and flies off with a few m/s.

Checks printed
--------------
  energy balance (kinetic + internal + wall losses against the initial kinetic energy; the internal energy
  holds the elastic, plastic, viscous and hourglass work), the kinetic energy at the end against the initial
  one, whole and without the rigid motion of the centre of mass (the bar rebounds elastically at a few m/s:
  its shape no longer changes), an elastic run (v = 10 m/s, A = 1e12 Pa: mean axial stress at
  mid-length against the 1D bar-wave value rho c_b v, c_b = sqrt(E/rho), contact time against 2 L0/c_b and the
  rebound velocity), mesh convergence (observed order and Richardson extrapolation) and a dt check (CFL 0.5 vs
  0.25).

Usage
-----
  (meshes: nr zones across the radius, nz = round(nr L0/D0) along the bar, i.e. zones of aspect dz/dr ~ 2)
  /usr/bin/python3 tests/verification/fem_taylor.py                 # the table (meshes 8, 16, 32; see --help)
  /usr/bin/python3 tests/verification/fem_taylor.py --meshes 8,16,32,64 --cases mu0.3_190
  /usr/bin/python3 tests/verification/fem_taylor.py --checks        # elastic run and dt check only
  /usr/bin/python3 tests/verification/fem_taylor.py --table output/fem_taylor/*.json   # one table of all runs
  Writes output/fem_taylor/fem_taylor[_<cases>_<meshes>].{md,json}.
Run time (wall clock on one core of a shared, loaded 2-core machine): 8x27 zones 3-14 s, 16x53 11-50 s, 32x107
65-257 s per case (the 190 m/s cases need 22000-31000 steps there); the default table (8 cases x 3 meshes):
the first 6 cases 1111 s, mu0.3_146 77 s (slip_146 not run yet);
--checks ~80 s; 64x213 (--meshes 64) about 8x the 32x107 time.  examples/taylor_bar/README.md has the results
("Independent finite-element reference").
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

D0, L0 = 7.62e-3, 25.4e-3
R0 = 0.5 * D0
T_END = 80e-6

# copper, share/materials/copper.opts
RHO0, C0, S_US, GAMMA0 = 8930.0, 3940.0, 1.489, 2.02
G = 46e9
JC = dict(A=90e6, B=292e6, n=0.31, C=0.025, m=1.09, tmelt=1356.0, troom=294.0, epsdot0=1.0, cv=383.0)
ETA_LIMIT = 0.8 / S_US  # Spall's compression limit (0.8 of the Hugoniot singularity): must not be reached

Q1, Q2 = 1.5, 0.06
K_HG = 0.1
DX32 = D0 / 32  # Spall's lattice spacing at N = 32
DZ32 = L0 / round(L0 / DX32)  # and its axial step
# Spall's impact face: particle centres within dx of the lowest centre, which sits ~dz/2 above the material's
# bottom, so the face covers the material up to ~dz/2 + dx above it: the FE's Df layer
DF_LAYER = 0.5 * DZ32 + DX32


# ------------------------------------------------------------------------------------------------------------
# material
# ------------------------------------------------------------------------------------------------------------
def eos_cold(rho):
    """cold part Pk(rho) and dPk/drho of the Mie-Grueneisen EOS (linear Us-up, Gamma rho = Gamma0 rho0)"""
    eta = 1.0 - RHO0 / rho
    K0 = RHO0 * C0 * C0
    comp = eta > 0
    den = 1.0 - S_US * np.where(comp, eta, 0.0)
    PH = K0 * eta / den ** 2
    dPH = K0 * (1.0 + S_US * eta) / den ** 3  # dP_H/deta
    f = 1.0 - 0.5 * GAMMA0 * eta
    Pk = np.where(comp, PH * f, K0 * eta)
    dPk_deta = np.where(comp, dPH * f - 0.5 * GAMMA0 * PH, K0)
    return Pk, dPk_deta * RHO0 / rho ** 2


def sound_speed2(rho, p):
    _, dPk = eos_cold(rho)
    c2 = dPk + p * GAMMA0 * RHO0 / rho ** 2
    return np.maximum(c2, 1e-8 * C0 * C0)


class JohnsonCook:
    def __init__(self, A=JC["A"]):
        self.A, self.B, self.n, self.C, self.m = A, JC["B"], JC["n"], JC["C"], JC["m"]
        self.dT = JC["tmelt"] - JC["troom"]

    def therm(self, e):
        T = JC["troom"] + e / JC["cv"]
        ts = (T - JC["troom"]) / self.dT
        with np.errstate(invalid="ignore"):
            th = 1.0 - np.power(np.clip(ts, 0.0, 1.0), self.m)
        return np.where(ts <= 0, 1.0, np.where(ts >= 1, 0.0, th))

    def hard(self, ep):
        epc = np.maximum(ep, 0.0)
        return self.A + self.B * np.power(epc, self.n)

    def rate(self, edot):
        return np.where(edot > JC["epsdot0"], 1.0 + self.C * np.log(np.maximum(edot, JC["epsdot0"]) / JC["epsdot0"]), 1.0)

    def yield_(self, ep, edot, th):
        return self.hard(ep) * self.rate(edot) * th

    def consistent(self, J, ep, th, dt):
        """plastic increment d solving f(d) = J - 3 G d - Y(ep + d, d/dt) = 0 for J > Y(ep, 0).
        Newton in u = ln d: g(u) = f(e^u) is strictly decreasing and concave (-3G e^u is concave, and so is
        -H(ep + e^u) R(u) since H(ep + e^u) is convex in u and R = max(1, 1 + C (u - ln(dt epsdot0))) is convex
        and increasing), so Newton started at the right end of the bracket, d0 = (J - Y(ep, 0))/(3G) where
        f(d0) <= 0, decreases monotonically to the root without overshoot; stopped at |du| < 1e-13 or
        |g| < 1e-15 J (round-off)."""
        B, n, C = self.B, self.n, self.C
        d = (J - self.hard(ep) * th) / (3.0 * G)
        idx = np.arange(J.size)
        for _ in range(60):
            dd, epd, thd = d[idx], ep[idx], th[idx]
            e1 = epd + dd
            pw = np.power(e1, n - 1.0)
            H = self.A + B * pw * e1
            rt = dd / (dt * JC["epsdot0"])
            act = rt > 1.0
            R = np.where(act, 1.0 + C * np.log(np.where(act, rt, 1.0)), 1.0)
            g = J[idx] - 3.0 * G * dd - H * R * thd
            gp = -3.0 * G * dd - thd * (B * n * pw * dd * R + H * np.where(act, C, 0.0))  # dg/du
            du = -g / gp
            d[idx] = dd * np.exp(du)
            idx = idx[(np.abs(du) > 1e-13) & (np.abs(g) > 1e-15 * J[idx])]  # converged, or at round-off
            if idx.size == 0:
                break
        else:
            raise RuntimeError("consistent return: Newton did not converge")
        return d


# ------------------------------------------------------------------------------------------------------------
# mesh and element
# ------------------------------------------------------------------------------------------------------------
def make_mesh(nr, nz):
    ri = np.linspace(0.0, R0, nr + 1)
    zj = np.linspace(0.0, L0, nz + 1)
    Rn, Zn = np.meshgrid(ri, zj)  # (nz+1, nr+1), node n = j (nr+1) + i
    i, j = np.meshgrid(np.arange(nr), np.arange(nz))
    n1 = (j * (nr + 1) + i).ravel()
    conn = np.stack([n1, n1 + 1, n1 + nr + 2, n1 + nr + 1], axis=1)  # counter-clockwise in (r, z)
    return Rn.ravel().copy(), Zn.ravel().copy(), conn


def geometry(r, z, conn):
    """area A, volume per radian V = int r dA, rbar, gradient operators bx, by (nzone, 4), hourglass gamma"""
    x = r[conn]
    y = z[conn]
    x1, x2, x3, x4 = x.T
    y1, y2, y3, y4 = y.T
    A = 0.5 * ((x3 - x1) * (y4 - y2) - (x4 - x2) * (y3 - y1))
    bx = np.stack([y2 - y4, y3 - y1, y4 - y2, y1 - y3], axis=1) / (2 * A)[:, None]
    by = np.stack([x4 - x2, x1 - x3, x2 - x4, x3 - x1], axis=1) / (2 * A)[:, None]
    xn = x[:, [1, 2, 3, 0]]
    yn = y[:, [1, 2, 3, 0]]
    V = np.sum((x + xn) * (x * yn - xn * y), axis=1) / 6.0
    rbar = 0.25 * x.sum(axis=1)
    h = np.array([1.0, -1.0, 1.0, -1.0])
    hx = x @ h
    hy = y @ h
    gam = h[None, :] - hx[:, None] * bx - hy[:, None] * by
    d13 = np.hypot(x3 - x1, y3 - y1)
    d24 = np.hypot(x4 - x2, y4 - y2)
    ell = A / np.maximum(d13, d24)
    return A, V, rbar, bx, by, gam, ell


# ------------------------------------------------------------------------------------------------------------
# the run
# ------------------------------------------------------------------------------------------------------------
def run(nr, nz=None, v0=190.0, wall="coulomb", mu=0.3, cfl=0.5, rate="consistent", A_jc=JC["A"], t_end=T_END,
        history=False, quiet=True):
    if nz is None:
        nz = int(round(nr * L0 / D0))
    t_wall0 = time.time()
    r, z, conn = make_mesh(nr, nz)
    nn, ne = r.size, conn.shape[0]
    jc = JohnsonCook(A_jc)
    A, V, rbar, bx, by, gam, ell = geometry(r, z, conn)
    mz = RHO0 * V
    mn = np.bincount(conn.ravel(), weights=np.repeat(0.25 * mz, 4), minlength=nn)
    axis = r == 0.0
    vr = np.zeros(nn)
    vz = np.full(nn, -v0)
    # zone state
    Srr = np.zeros(ne)
    Szz = np.zeros(ne)
    Stt = np.zeros(ne)
    Srz = np.zeros(ne)
    e = np.zeros(ne)
    p = np.zeros(ne)
    q = np.zeros(ne)
    rho = mz / V
    ep = np.zeros(ne)
    edot_p = np.zeros(ne)  # plastic strain rate of the previous step (rate = plastic)
    fr = np.zeros(nn)
    fz = np.zeros(nn)
    KE0 = 0.5 * np.sum(mn * (vr ** 2 + vz ** 2))
    w_wall = 0.0  # kinetic energy removed by the wall
    w_hg = 0.0
    w_f = 0.0
    t = 0.0
    c2 = sound_speed2(rho, p)
    cs = np.sqrt(c2)
    cl = np.sqrt(c2 + 4 * G / (3 * rho))
    dt = cfl * np.min(ell / cl)
    dt_prev = dt
    step = 0
    hist = []
    conn_f = conn.ravel()
    max_eta = 0.0
    min_dt = dt
    while t < t_end * (1 - 1e-12):
        dt = min(dt, t_end - t)
        # --- velocities to n+1/2: a = f/m (f at time n), leapfrog with variable step
        dtv = 0.5 * (dt_prev + dt) if step > 0 else dt
        vr_p = vr + dtv * fr / mn
        vz_p = vz + dtv * fz / mn
        vr_p[axis] = 0.0
        # rigid wall z = 0
        zp = z + dt * vz_p
        hit = zp < 0.0
        if np.any(hit):
            vz_new = -z[hit] / dt
            dvn = vz_new - vz_p[hit]  # >= 0
            vrh = vr_p[hit]
            if wall == "stick":
                vr_new = np.zeros_like(vrh)
            elif wall == "slip":
                vr_new = vrh
            else:
                lim = mu * dvn
                vr_new = np.where(np.abs(vrh) <= lim, 0.0, vrh - np.sign(vrh) * lim)
            # work of the wall impulse m (v_new - v_pred) over the step: impulse x mean velocity (v_old + v_new)/2
            # (the leapfrog identity m (v1^2 - v0^2)/2 = (dt f + I) (v1 + v0)/2); booked as energy removed
            mh = mn[hit]
            w_wall -= 0.5 * np.sum(mh * ((vr_new - vrh) * (vr_new + vr[hit]) + (vz_new - vz_p[hit]) * (vz_new + vz[hit])))
            vr_p[hit] = vr_new
            vz_p[hit] = vz_new
        w_f += 0.5 * dtv * np.sum(fr * (vr + vr_p) + fz * (vz + vz_p))  # work of the internal forces
        vr, vz = vr_p, vz_p
        # --- positions to n+1, half-step geometry
        rh = r + 0.5 * dt * vr
        zh = z + 0.5 * dt * vz
        r = r + dt * vr
        z = z + dt * vz
        r[axis] = 0.0
        Ah, Vh, rbh, bxh, byh, gamh, _ = geometry(rh, zh, conn)
        vre = vr[conn]
        vze = vz[conn]
        drr = np.sum(bxh * vre, axis=1)
        dzz = np.sum(byh * vze, axis=1)
        drz_a = np.sum(byh * vre, axis=1)  # dvr/dz
        dzr_a = np.sum(bxh * vze, axis=1)  # dvz/dr
        drz = 0.5 * (drz_a + dzr_a)
        w = 0.5 * (drz_a - dzr_a)
        dtt = 0.25 * vre.sum(axis=1) / rbh
        trd = drr + dzz + dtt
        # --- deviatoric stress: Jaumann + elastic trial
        t3 = trd / 3.0
        nSrr = Srr + dt * (2 * G * (drr - t3) + 2 * w * Srz)
        nSzz = Szz + dt * (2 * G * (dzz - t3) - 2 * w * Srz)
        nStt = Stt + dt * (2 * G * (dtt - t3))
        nSrz = Srz + dt * (2 * G * drz + w * (Szz - Srr))
        J = np.sqrt(1.5 * (nSrr ** 2 + nSzz ** 2 + nStt ** 2 + 2 * nSrz ** 2))
        th = jc.therm(e)
        depsp = np.zeros(ne)
        if rate == "consistent":
            y0 = jc.hard(ep) * th
            pl = np.nonzero(J > y0)[0]
            if pl.size:
                d = jc.consistent(J[pl], ep[pl], th[pl], dt)
                depsp[pl] = d
                fac = (J[pl] - 3 * G * d) / J[pl]
        else:
            Y = jc.yield_(ep, edot_p, th)
            pl = np.nonzero(J > Y)[0]
            if pl.size:
                d = (J[pl] - Y[pl]) / (3 * G)
                depsp[pl] = d
                fac = Y[pl] / J[pl]
        if pl.size:
            nSrr[pl] *= fac
            nSzz[pl] *= fac
            nStt[pl] *= fac
            nSrz[pl] *= fac
        ep = ep + depsp
        edot_p = depsp / dt
        # --- artificial viscosity (half step), hourglass (half-step velocities)
        # (sound speeds of the state at n: cs bulk, cl = sqrt(c^2 + 4G/(3 rho)) longitudinal)
        rho_h = mz / Vh
        lq = np.sqrt(Ah)
        q = np.where(trd < 0, rho_h * lq * (Q1 * Q1 * lq * trd * trd - Q2 * cs * trd), 0.0)
        qhr = np.sum(gamh * vre, axis=1)
        qhz = np.sum(gamh * vze, axis=1)
        chg = 0.25 * K_HG * rho_h * cl * Vh / lq
        p_hg = chg * (qhr ** 2 + qhz ** 2)  # hourglass power (>= 0)
        # --- energy and pressure at n+1
        A1, V1, rb1, bx1, by1, gam1, ell1 = geometry(r, z, conn)
        if np.any(A1 <= 0):
            raise RuntimeError(f"inverted zone at t = {t:.3e} (step {step}, nr {nr})")
        rho1 = mz / V1
        Pk1, _ = eos_cold(rho1)
        Sdd = 0.5 * ((Srr + nSrr) * drr + (Szz + nSzz) * dzz + (Stt + nStt) * dtt + 2 * (Srz + nSrz) * drz)
        beta = dt * Vh / mz
        rhs = e + beta * (Sdd - q * trd - 0.5 * (p + Pk1) * trd) + dt * p_hg / mz
        e = rhs / (1.0 + 0.5 * beta * GAMMA0 * RHO0 * trd)
        p = Pk1 + GAMMA0 * RHO0 * e
        w_hg += dt * np.sum(p_hg)
        Srr, Szz, Stt, Srz = nSrr, nSzz, nStt, nSrz
        rho = rho1
        max_eta = max(max_eta, float(np.max(1 - RHO0 / rho)))
        # --- forces at n+1 (stress at n+1, viscous terms from the half step)
        sp = p + q
        srr = Srr - sp
        szz = Szz - sp
        stt = Stt - sp
        Vc = V1[:, None]
        far = -Vc * (bx1 * srr[:, None] + by1 * Srz[:, None] + (stt / (4 * rb1))[:, None])
        faz = -Vc * (bx1 * Srz[:, None] + by1 * szz[:, None])
        far -= (chg * qhr)[:, None] * gam1
        faz -= (chg * qhz)[:, None] * gam1
        fr = np.bincount(conn_f, weights=far.ravel(), minlength=nn)
        fz = np.bincount(conn_f, weights=faz.ravel(), minlength=nn)
        t += dt
        step += 1
        dt_prev = dt
        c2 = sound_speed2(rho, p)
        cs = np.sqrt(c2)
        cl = np.sqrt(c2 + 4 * G / (3 * rho))
        dt_new = cfl * np.min(ell1 / (cl + 2 * Q1 * Q1 * ell1 * np.abs(np.minimum(trd, 0.0))))
        min_dt = min(min_dt, dt_new)
        dt = min(dt_new, 1.1 * dt)
        if history and (step % 20 == 0 or t >= t_end * (1 - 1e-12)):
            KE = 0.5 * np.sum(mn * (vr ** 2 + vz ** 2))
            jmid = nz // 2
            lay = slice(jmid * nr, (jmid + 1) * nr)
            smid = np.sum(szz[lay] * V1[lay]) / np.sum(V1[lay])
            wall_f = np.sum(fz[z < 1e-12])  # reaction of the wall ~ - force of the bar on the wall nodes
            hist.append((t, KE, smid, float(np.sum(mn * vz) / np.sum(mn)), float(-wall_f)))
    KE = 0.5 * np.sum(mn * (vr ** 2 + vz ** 2))
    IE = float(np.sum(mz * e))
    zmin = z.min()
    lf = z.max() - zmin
    df = 2 * r[z < zmin + DF_LAYER].max()
    df_dz = 2 * r[z < zmin + DZ32].max()
    df_face = 2 * r[z < zmin + 1e-9].max()
    res = dict(khg=K_HG, nr=nr, nz=nz, v=v0, wall=wall, mu=mu, cfl=cfl, rate=rate, A=A_jc, t=t, steps=step, min_dt=min_dt,
               Lf=float(lf), Df=float(df), Df_dz=float(df_dz), Df_face=float(df_face), zmin=float(zmin),
               KE0=float(KE0), KE=float(KE), IE=IE, W_f=float(w_f), W_wall=float(w_wall), W_hg=float(w_hg),
               dE=float((KE + IE + w_wall - KE0) / KE0), KE_end=float(KE / KE0),
               vcm=float(np.sum(mn * vz) / np.sum(mn)),
               KE_def=float((KE - 0.5 * np.sum(mn) * (np.sum(mn * vz) / np.sum(mn)) ** 2) / KE0),
               eps_max=float(ep.max()), max_eta=max_eta, wall_s=time.time() - t_wall0)
    assert max_eta < ETA_LIMIT, "compression beyond Spall's EOS limit: the EOS used here would differ"
    # final outline: the nodes of the bottom row, the outer column and the top row (for profiles)
    nrow = nr + 1
    outline = np.concatenate([np.arange(nrow), np.arange(nz + 1) * nrow + nr, nz * nrow + np.arange(nrow)])
    res["outline"] = [[float(r[k]), float(z[k] - zmin)] for k in outline]
    if history:
        res["hist"] = hist
    if not quiet:
        print(f"  nr {nr:3d} nz {nz:3d} v {v0:.0f} {wall:7s} mu {mu} cfl {cfl} {rate}: Lf {1e3 * lf:.3f} mm "
              f"Df {1e3 * df:.3f} mm (dz layer {1e3 * df_dz:.3f}, face {1e3 * df_face:.3f}) steps {step} max eps_p {ep.max():.2f} "
              f"dE/KE0 {res['dE']:+.1e} KE/KE0 {res['KE_end']:.1e} vcm {res['vcm']:+.2f} m/s KE-rigid {res['KE_def']:.1e} wall {w_wall / KE0:.2e} hg {w_hg / KE0:.1e} "
              f"IE/KE0 {IE / KE0:.4f} -Wf/KE0 {-w_f / KE0:.4f} ({res['wall_s']:.0f} s)", flush=True)
    return res


# ------------------------------------------------------------------------------------------------------------
# checks and post-processing
# ------------------------------------------------------------------------------------------------------------
def richardson(f, ratio=2.0):
    """(order p, value, uncertainty, used) from the last three values of a sequence refined by `ratio`.
    Monotone with 0.5 <= p <= 4: Richardson extrapolation with the observed p, and as uncertainty Roache's grid
    convergence index for a three-mesh study, 1.25 |f_ext - f_finest| (Roache 1998, Verification and Validation in
    Computational Science and Engineering, ch. 5), but not less than the last change |f_finest - f_middle| (with
    only three meshes, the coarsest 8 zones across the radius, the observed order is itself uncertain).  Otherwise (oscillating,
    diverging or an implausible p: the meshes are not in the asymptotic range) the value of the finest mesh with
    Roache's two-mesh GCI for an assumed first order, 3 |last change|."""
    f1, f2, f3 = f[-3:]
    d1, d2 = f2 - f1, f3 - f2
    p = math.log(abs(d1 / d2)) / math.log(ratio) if d1 * d2 > 0 else float("nan")
    if 0.5 <= p <= 4.0:
        ext = f3 + d2 / (ratio ** p - 1)
        return p, ext, max(1.25 * abs(ext - f3), abs(d2)), True
    return p, f3, 3.0 * abs(d2), False


def elastic_check(nr=16):
    """v = 10 m/s, A = 1e12 Pa (elastic): axial stress at mid-length vs rho c_b v, contact time, rebound"""
    v = 10.0
    K = RHO0 * C0 ** 2
    E = 9 * K * G / (3 * K + G)
    cb = math.sqrt(E / RHO0)
    res = run(nr, v0=v, wall="slip", A_jc=1e12, t_end=30e-6, history=True)
    h = np.array(res["hist"])
    t, KE, smid, vcm, fwall = h.T
    t_arr = 0.5 * L0 / cb
    win = (t > t_arr + 0.25 * L0 / cb) & (t < t_arr + 0.75 * L0 / cb)
    s_plateau = float(np.mean(smid[win]))
    in_contact = fwall > 1e-3 * np.max(fwall)
    t_contact = float(t[np.nonzero(in_contact)[0][-1]])
    print(f"elastic run (nr {nr}, v {v} m/s, A 1e12 Pa, frictionless wall, to 30 us, {res['wall_s']:.0f} s):")
    print(f"  mean sigma_zz at z = L0/2 over t in [{1e6 * (t_arr + 0.25 * L0 / cb):.1f}, "
          f"{1e6 * (t_arr + 0.75 * L0 / cb):.1f}] us: {s_plateau / 1e6:.1f} MPa; 1D bar wave -rho c_b v = "
          f"{-RHO0 * cb * v / 1e6:.1f} MPa (c_b = sqrt(E/rho) = {cb:.0f} m/s, E = {E / 1e9:.1f} GPa): "
          f"ratio {s_plateau / (-RHO0 * cb * v):.3f}")
    print(f"  last wall contact at {1e6 * t_contact:.2f} us; 2 L0/c_b = {1e6 * 2 * L0 / cb:.2f} us; "
          f"rebound: centre-of-mass velocity at 30 us {vcm[-1]:+.2f} m/s (1D: +{v:.0f}), KE/KE0 {KE[-1] / KE[0]:.3f}")
    print(f"  energy: dE/KE0 {res['dE']:+.1e}, wall {res['W_wall'] / res['KE0']:.2e}, max eps_p {res['eps_max']:.1e}")
    return dict(sigma=s_plateau, sigma_1d=-RHO0 * cb * v, t_contact=t_contact, t_1d=2 * L0 / cb, vcm=float(vcm[-1]),
                ke_ratio=float(KE[-1] / KE[0]), dE=res["dE"], wall_s=res["wall_s"])


CASES = {"slip_190": (190, "slip", 0.0), "stick_190": (190, "stick", 0.0), "mu0.3_190": (190, "coulomb", 0.3),
         "slip_130": (130, "slip", 0.0), "stick_130": (130, "stick", 0.0), "mu0.3_130": (130, "coulomb", 0.3),
         "mu0.3_146": (146, "coulomb", 0.3), "slip_146": (146, "slip", 0.0)}


def case_of(r):
    for name, (v, wall, mu) in CASES.items():
        if r["v"] == v and r["wall"] == wall and (wall != "coulomb" or r["mu"] == mu):
            return name
    return None


def table(runs, rate="consistent", cfl=0.5):
    """markdown table of Lf, Df per case x mesh from a list of run results (the last run of a kind wins), with the
    Richardson values from the three finest meshes (refinement ratio 2)"""
    sel = {}
    for r in runs:
        if r["rate"] == rate and r["cfl"] == cfl and r["A"] == JC["A"] and r.get("khg", 0.1) == K_HG and abs(r["t"] - T_END) < 1e-9:
            name = case_of(r)
            if name:
                sel[(name, r["nr"])] = r
    meshes = sorted({k[1] for k in sel})
    lines = ["| case | v (m/s) | wall | " + " | ".join(f"Lf {m}x{int(round(m * L0 / D0))}" for m in meshes)
             + " | Lf order | **Lf (mm)** | " + " | ".join(f"Df {m}" for m in meshes)
             + " | Df order | **Df (mm)** | Df face (finest) | max dE/KE0 | KE_end/KE0 | (KE_end - rigid)/KE0 |",
             "|---" * (11 + 2 * len(meshes)) + "|"]
    rows = {}
    for name, (v, wall, mu) in CASES.items():
        rs = [sel[(name, m)] for m in meshes if (name, m) in sel]
        if not rs:
            continue
        ms = [r["nr"] for r in rs]
        row = {}
        for key in ("Lf", "Df"):
            f = [r[key] for r in rs]
            if len(f) >= 3 and ms[-1] == 2 * ms[-2] == 4 * ms[-3]:
                row[key] = richardson(f, 2.0)
            else:
                row[key] = (float("nan"), f[-1], 3 * abs(f[-1] - f[-2]) if len(f) > 1 else float("nan"), False)
        rows[name] = dict(row, finest=ms[-1])
        cell = {r["nr"]: r for r in rs}
        wl = {"slip": "frictionless", "stick": "sticking", "coulomb": f"Coulomb mu {mu}"}[wall]
        pL, eL, uL, okL = row["Lf"]
        pD, eD, uD, okD = row["Df"]
        lines.append(f"| {name} | {v:.0f} | {wl} | "
                     + " | ".join(f"{1e3 * cell[m]['Lf']:.3f}" if m in cell else "-" for m in meshes)
                     + f" | {pL:.2f}{'' if okL else ' (not used)'} | **{1e3 * eL:.3f} +- {1e3 * uL:.3f}** | "
                     + " | ".join(f"{1e3 * cell[m]['Df']:.3f}" if m in cell else "-" for m in meshes)
                     + f" | {pD:.2f}{'' if okD else ' (not used)'} | **{1e3 * eD:.3f} +- {1e3 * uD:.3f}** | {1e3 * rs[-1]['Df_face']:.2f} "
                     f"| {max(abs(r['dE']) for r in rs):.1e} | {max(r['KE_end'] for r in rs):.1e} "
                     f"| {max(r['KE_def'] for r in rs):.1e} |")
    return "\n".join(lines), rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", default="8,16,32", help="zones across the radius (nz = round(nr L0/D0))")
    ap.add_argument("--cases", default=",".join(CASES), help="comma list of " + ", ".join(CASES))
    ap.add_argument("--rate", default="consistent", choices=["consistent", "plastic"])
    ap.add_argument("--cfl", type=float, default=0.5)
    ap.add_argument("--checks", action="store_true", help="elastic run and dt check only")
    ap.add_argument("--nochecks", action="store_true", help="skip the elastic run and the dt check")
    ap.add_argument("--table", nargs="+", metavar="JSON", help="only print the table of the runs stored in these files")
    ap.add_argument("--khg", type=float, default=K_HG, help="hourglass viscosity coefficient (sensitivity runs)")
    ap.add_argument("--out", default=os.path.join("output", "fem_taylor"))
    a = ap.parse_args()
    globals()["K_HG"] = a.khg
    if a.table:
        runs = sum((json.load(open(f))["runs"] for f in a.table), [])
        txt, _ = table(runs, a.rate, a.cfl)
        print(txt)
        with open(os.path.join(a.out, "fem_taylor_table.md"), "w") as fh:
            fh.write(f"FE reference (fem_taylor.py, {a.rate} rate, CFL {a.cfl}), t = {1e6 * T_END:.0f} us, from "
                     f"{', '.join(a.table)}\n\n{txt}\n")
        return
    os.makedirs(a.out, exist_ok=True)
    meshes = [int(m) for m in a.meshes.split(",")]
    t0 = time.time()
    allruns = []
    checks = {}
    tag = "" if a.cases == ",".join(CASES) and a.meshes == "8,16,32" else "_" + a.cases.replace(",", "-") + "_" + a.meshes.replace(",", "-")
    tag += "" if a.rate == "consistent" else "_" + a.rate
    tag += "" if a.cfl == 0.5 else f"_cfl{a.cfl}"
    tag += "" if a.khg == 0.1 else f"_khg{a.khg}"
    if a.checks:
        tag = "_checks"
    jpath = os.path.join(a.out, f"fem_taylor{tag}.json")
    if not a.nochecks:
        checks["elastic"] = elastic_check()
        print("dt check (nr 16, 190 m/s, mu 0.3):")
        r1 = run(16, cfl=0.5, quiet=False)
        r2 = run(16, cfl=0.25, quiet=False)
        checks["dt"] = dict(Lf=(r1["Lf"], r2["Lf"]), Df=(r1["Df"], r2["Df"]))
        print(f"  CFL 0.5 -> 0.25: Lf {1e3 * r1['Lf']:.3f} -> {1e3 * r2['Lf']:.3f} mm, "
              f"Df {1e3 * r1['Df']:.3f} -> {1e3 * r2['Df']:.3f} mm")
        allruns += [r1, r2]
    if a.checks:
        with open(jpath, "w") as fh:
            json.dump(dict(checks=checks, runs=allruns), fh, indent=1, default=float)
        return
    for name in a.cases.split(","):
        v, wall, mu = CASES[name]
        print(f"case {name} ({a.rate} rate):")
        for m in meshes:
            allruns.append(run(m, v0=v, wall=wall, mu=mu, cfl=a.cfl, rate=a.rate, quiet=False))
            with open(jpath, "w") as fh:
                json.dump(dict(checks=checks, runs=allruns), fh, indent=1, default=float)
    txt, _ = table(allruns, a.rate, a.cfl)
    print(txt)
    with open(jpath.replace(".json", ".md"), "w") as fh:
        fh.write(f"FE reference (fem_taylor.py, {a.rate} rate, CFL {a.cfl}), t = {1e6 * T_END:.0f} us\n\n{txt}\n")
    print(f"total {time.time() - t0:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
