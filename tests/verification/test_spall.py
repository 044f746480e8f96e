#!/usr/bin/python3
"""Spall in a symmetric plate impact (1D uniaxial strain): a flyer of thickness d
strikes a target of thickness 2d of the same brittle material; the release waves
from the flyer's rear face and from the target's free surface meet at depth d
below the free surface, where the target spalls.

Scene (written by this script): 1D, flyer x in [-d, 0] at v0 = 50 m/s, target
x in [0, 2d] at rest, d = 10 mm, spacing 0.1 mm (h = 0.12 mm), separate bodies
(contact).  Material: linear EOS rho0 2700, c0 3144 m/s (K = 26.7 GPa), elastic
G = 22.7 GPa (the basalt moduli of Benz & Asphaug 1994), Grady-Kipp damage with
1D Weibull constants k = 5e19 m^-1, m = 6 (test values: kV = 1e18 for the target
of length V = 2d, so eps_1 = (1/kV)^(1/m) = 1.0e-3, eps_M ~ 3.3e-3).

Analysis (linear elasticity in uniaxial strain, c_L = sqrt((K + 4G/3)/rho0) =
4593 m/s, impedance Z = rho0 c_L):
* impact: both plates are compressed to sigma = -Z v0/2 = -310 MPa, particle
  velocity v0/2;
* the flyer's compression reflects at its rear free surface (t = d/c) as a release
  that enters the target at t = 2d/c: front x = c t - 2d;
* the target's compression reflects at its free surface (t = 2d/c): front
  x = 4d - c t;
* they meet at x = d (depth d below the free surface x = 2d) at t_m = 3d/c =
  6.53 us; behind each release the material is stress free, at v = 0 on the
  flyer side and v = v0 on the free-surface side, so where they cross the target
  goes into tension sigma = +Z v0/2 = +310 MPa, i.e. eps_t = Z v0/(2E) = 5.8e-3
  > eps_M: every flaw at the meeting point activates and, in 1D, D grows to 1
  within R_s/c_g = (dx/2)/(0.4 c_L) = 27 ns; the spall relieves the tension
  before it spreads far.  Ideal outcome: a spall plane at x = d; the scab
  [d, 2d] flies off at v0, the rest of the target and the flyer stay at rest.

Checks (tolerances):
* compressive plateau in the target before any reflection (t = d/(2c)):
  median sigma_xx within 2 % of -Z v0/2 (AV ringing at the front is ~1 %);
* damage appears (first snapshot with D > 0, snapshots every 0.05 us) at t_m
  within 2h/c + dt_out = 0.10 us: the AV-smeared release fronts (width ~ 4h)
  overlap up to 2h/c before the ideal meeting time;
* spall plane: D-weighted mean initial x of the target particles with D >= 0.5 at
  t = 3.5 d/c (after the spall, before the reflected waves reach the impact
  face), as a depth below the free surface, within 3h of d (the damaged zone is
  ~1 mm wide; its position inside depends on which flaws the tension activates
  before the relief arrives);
* at t_end = 5d/c: the particle of the free surface and a particle near the impact
  face are in different fragments (the target is spalled); the scab (fragment of
  the free-surface particle) moves at v0 within 10 % (momentum trapped in the
  scab; the damaged zone and the SPH smearing of the pulse take a few %), the
  flyer and the rest of the target are at rest within 0.05 v0.
"""

import math
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from vcommon import Table, write_scene  # noqa: E402
from spall.run import run_spall  # noqa: E402
from spall.io import read_snapshot, list_snapshots  # noqa: E402

RHO0, C0, G = 2700.0, 3144.0, 22.7e9
K = RHO0 * C0 ** 2
E = 9 * K * G / (3 * K + G)
CL = math.sqrt((K + 4 * G / 3) / RHO0)
Z = RHO0 * CL
V0 = 50.0
D_FLYER = 0.010
DX = 1e-4
H = 1.2 * DX
DT_OUT = 0.05e-6
T_MEET = 3 * D_FLYER / CL
T_END = 5 * D_FLYER / CL
WK, WM = 5e19, 6.0

SCENE = f"""-dim 1
-domain_lower -0.02
-domain_upper 0.03
-domain_bc_x open
-bodies flyer,target
-material_rock_eos_type linear
-material_rock_eos_rho0 {RHO0}
-material_rock_eos_c0 {C0}
-material_rock_strength_type elastic
-material_rock_shear_modulus {G}
-material_rock_damage_type grady_kipp
-material_rock_weibull_k {WK}
-material_rock_weibull_m {WM}
-body_flyer_shape box
-body_flyer_lower {-D_FLYER}
-body_flyer_upper 0
-body_flyer_spacing {DX}
-body_flyer_material rock
-body_flyer_velocity {V0}
-body_target_shape box
-body_target_lower 0
-body_target_upper {2 * D_FLYER}
-body_target_spacing {DX}
-body_target_material rock
-ts_max_time {T_END!r}
-output_interval {DT_OUT}
-output_prefix spall
-progress_interval 0
"""


def sxx(s):
    return -s["pressure"] + s["deviatoric_stress"][:, 0]


def main():
    tab = Table("verify_spall: symmetric plate impact, spall at depth d (1D)")
    scene = write_scene("spall_scene", SCENE, "spall.opts")
    _, _, _, outdir = run_spall(scene, 1, [], tag="spall", timeout=600)
    paths = list_snapshots(outdir, "spall")
    s0 = read_snapshot(paths[0])
    x0 = s0["position"][:, 0]
    tgt = s0["body"] == 1
    fly = s0["body"] == 0
    x_free = float(x0[tgt].max())        # last target particle (the free surface is dx/2 beyond)
    surf = 2 * D_FLYER
    tab.section("analysis")
    tab.info("c_L [m/s], Z [kg/m^2/s], E [GPa]", f"{CL:.1f}, {Z:.4g}, {E / 1e9:.2f}")
    tab.info("predicted stress -Z v0/2 [MPa], eps_t in tension", f"{-Z * V0 / 2e6:.1f}, {Z * V0 / (2 * E):.3e}")
    tab.info("predicted meeting time 3d/c_L [us], depth [mm]", f"{T_MEET * 1e6:.4f}, {D_FLYER * 1e3:.2f}")

    times = []
    t_first, s_first, s_eval, s_plateau = None, None, None, None
    for p in paths:
        s = read_snapshot(p)
        times.append(s["time"])
        if s_plateau is None and s["time"] >= 0.5 * D_FLYER / CL:
            s_plateau = s
        if t_first is None and np.any(s["damage"][tgt] > 0):
            t_first, s_first = s["time"], s
        if s_eval is None and s["time"] >= 3.5 * D_FLYER / CL:
            s_eval = s
    s_end = read_snapshot(paths[-1])

    tab.section("compression")
    x = s_plateau["position"][:, 0]
    behind = tgt & (x0 < 0.5 * D_FLYER - 4 * H) & (x0 > 4 * H)   # compressed zone: front at c t = d/2
    sig = float(np.median(sxx(s_plateau)[behind]))
    tab.rel(f"target sigma_xx at t = {s_plateau['time'] * 1e6:.2f} us (median of {int(behind.sum())}) [Pa]", sig, -Z * V0 / 2, 0.02)

    tab.section("spall")
    if t_first is None:
        tab.true("damage appeared in the target", False)
        tab.finish()
    band = 2 * H / CL + DT_OUT
    tab.abs("time of the first damage [us] vs 3d/c_L", t_first * 1e6, T_MEET * 1e6, band * 1e6)
    first = tgt & (s_first["damage"] > 0)
    tab.info("depth of the first damaged particle(s) [mm]", ", ".join(f"{(surf - v) * 1e3:.2f}" for v in x0[first]))
    Dv = s_eval["damage"]
    zone = tgt & (Dv >= 0.5)
    xs = float(np.sum(Dv[zone] * x0[zone]) / np.sum(Dv[zone]))
    tab.info(f"t_eval = {s_eval['time'] * 1e6:.2f} us: particles with D >= 0.5, zone depth range [mm]",
             f"{int(zone.sum())}, [{(surf - x0[zone].max()) * 1e3:.2f}, {(surf - x0[zone].min()) * 1e3:.2f}]")
    tab.abs(f"spall plane depth below the free surface [mm] (tol 3h = {3 * H * 1e3:.2f})", (surf - xs) * 1e3, D_FLYER * 1e3, 3 * H * 1e3)
    tab.info("damage-peak (max D, first of equal) depth [mm]", (surf - x0[tgt][np.argmax(Dv[tgt])]) * 1e3)
    stray = tgt & (s_end["damage"] >= 0.5) & (np.abs(x0 - D_FLYER) > 3e-3)
    tab.info("t_end: particles with D >= 0.5 away from the spall zone (surface artefacts)", int(stray.sum()))

    tab.section(f"fragments at t_end = {s_end['time'] * 1e6:.2f} us")
    fr = s_end["fragment"]
    i_free = int(np.where(tgt & (x0 == x_free))[0][0])
    i_face = int(np.argsort(np.where(tgt, x0, np.inf))[5])  # 6th particle from the impact face (the face particle may be damaged)
    tab.true("free-surface and impact-side particles in different fragments", fr[i_free] != fr[i_face] and min(fr[i_free], fr[i_face]) >= 0,
             f"fragments {fr[i_free]}, {fr[i_face]}")
    v = s_end["velocity"][:, 0]
    m = s_end["mass"]
    scab = fr == fr[i_free]
    tab.info("scab particles, thickness [mm]", f"{int(scab.sum())}, {scab.sum() * DX * 1e3:.2f}")
    tab.rel("scab velocity (mass-weighted) vs v0 [m/s]", float(np.sum(m[scab] * v[scab]) / np.sum(m[scab])), V0, 0.10)
    tab.abs("flyer velocity (mass-weighted) [m/s]", float(np.sum(m[fly] * v[fly]) / np.sum(m[fly])), 0.0, 0.05 * V0)
    rest = tgt & (fr == fr[i_face])
    tab.info("rest of the target: particles", int(rest.sum()))
    tab.abs("rest of the target: velocity (mass-weighted) [m/s]", float(np.sum(m[rest] * v[rest]) / np.sum(m[rest])), 0.0, 0.05 * V0)
    tab.finish()


if __name__ == "__main__":
    main()
