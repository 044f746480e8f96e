#!/usr/bin/python3
"""The spall plate of test_spall.py in axisymmetric geometry (-geometry axisymmetric): fracture with flaws per
volume of revolution, bitwise on 1, 2 and 3 ranks.

Scene (written here): discs of radius R = 60 mm on the axis (x = r, y = z), flyer z in [-d, 0] at v0 = 50 m/s onto
a target z in [0, 2d], d = 10 mm, spacing 1 mm (h = 1.2 mm), the material of test_spall.py (linear EOS rho0 2700,
c0 3144, elastic G = 22.7 GPa, Grady-Kipp damage).  Weibull m = 12, k = 4.4e39 m^-3 (k V = 1e36 for the target's
volume of revolution V = pi R^2 2d: eps_1 = 1e-3; the innermost rings hold a flaw share r/sum r ~ 1/(60 N), so the
largest first index M ~ 60 N ln N and eps_M = eps_1 M^(1/m) ~ 3.9e-3 stays below the tensile strain 5.8e-3 of
the spall plane, as in test_spall.py).  Near the axis the plates are in uniaxial strain until the release from
the rim arrives, at R/c_L = 13 us > t_end = 5d/c_L = 10.9 us, so the 1D analysis of test_spall.py holds for
r < R - c_L t_end = 10 mm; the checks use the particles within r < 10 mm at t = 0.

Checks (the tolerances of test_spall.py, with this h):
* spall plane: D-weighted mean initial z of the target particles (r < 10 mm) with D >= 0.5 at t = 3.5 d/c_L, as a
  depth below the free surface, within 3h of d;
* at t_end: the free-surface particle and the 6th particle from the impact face on the axis are in different
  fragments; the scab (fragment of the axis free-surface particle, its rings within r < 10 mm) moves at v0 within
  10 % (measured 45.8 m/s: -8.5 %, coarser than test_spall.py's 0.1 mm); the rest of the target near the axis
  (printed); the fragment table holds 3D masses: the sum of the fragment masses equals 2 pi sum m over the
  particles in fragments (rel 1e-12);
* 1, 2 and 3 ranks: positions, velocities, damage and fragment numbers bitwise identical.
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
CL = math.sqrt((K + 4 * G / 3) / RHO0)
V0, D, R, DX = 50.0, 0.010, 0.060, 1e-3
H = 1.2 * DX
T_EVAL, T_END = 3.5 * D / CL, 5 * D / CL
WM = 12.0
WK = 1e36 / (math.pi * R ** 2 * 2 * D)

SCENE = f"""-dim 2
-geometry axisymmetric
-domain_lower 0,-0.02
-domain_upper 0.07,0.03
-domain_bc_x_lower symmetry
-bodies flyer,target
-material_rock_eos_type linear
-material_rock_eos_rho0 {RHO0}
-material_rock_eos_c0 {C0}
-material_rock_strength_type elastic
-material_rock_shear_modulus {G}
-material_rock_damage_type grady_kipp
-material_rock_weibull_k {WK!r}
-material_rock_weibull_m {WM}
-body_flyer_shape box
-body_flyer_lower 0,{-D}
-body_flyer_upper {R},0
-body_flyer_spacing {DX}
-body_flyer_material rock
-body_flyer_velocity 0,{V0}
-body_target_shape box
-body_target_lower 0,0
-body_target_upper {R},{2 * D}
-body_target_spacing {DX}
-body_target_material rock
-ts_max_time {T_END!r}
-output_interval {T_EVAL!r}
-output_prefix spall
-progress_interval 0
"""


def by_id(s):
    o = np.argsort(s["id"])
    return {k: (v[o] if isinstance(v, np.ndarray) and v.shape[:1] == o.shape else v) for k, v in s.items()}


def main():
    tab = Table("verify_spall_axisym: spall plate in axisymmetric geometry")
    scene = write_scene("spall_axi_scene", SCENE, "spall_axi.opts")
    outs = {}
    for np_ in (1, 2, 3):
        _, _, _, outs[np_] = run_spall(scene, np_, [], tag=f"spall_axi_np{np_}", timeout=600)
    paths = list_snapshots(outs[1], "spall")
    s0 = by_id(read_snapshot(paths[0]))
    r0, z0 = s0["position"][:, 0], s0["position"][:, 1]
    tgt = s0["body"] == 1
    ax = tgt & (r0 < 0.010)
    surf = 2 * D
    tab.section("spall near the axis (r < 10 mm)")
    se = by_id(read_snapshot(paths[1]))
    tab.info("t_eval [us]", se["time"] * 1e6)
    Dv = se["damage"]
    zone = ax & (Dv >= 0.5)
    tab.info("particles with D >= 0.5 near the axis", int(zone.sum()))
    depth = surf - float(np.sum(Dv[zone] * z0[zone]) / np.sum(Dv[zone])) if zone.sum() else float("nan")
    tab.abs(f"spall plane depth below the free surface [mm] (tol 3h = {3 * H * 1e3:.1f})", depth * 1e3, D * 1e3, 3 * H * 1e3)
    s = by_id(read_snapshot(paths[-1]))
    tab.info("t_end [us]", s["time"] * 1e6)
    fr = s["fragment"]
    i_free = int(np.where(ax & (z0 == z0[tgt].max()))[0][np.argmin(r0[ax & (z0 == z0[tgt].max())])])
    zf = np.unique(z0[tgt])[5]  # 6th row from the impact face (the face rows may be damaged, as in test_spall.py)
    i_face = int(np.where(ax & (z0 == zf))[0][np.argmin(r0[ax & (z0 == zf)])])
    tab.true("axis free-surface and impact-face particles in different fragments", fr[i_free] != fr[i_face] and min(fr[i_free], fr[i_face]) >= 0,
             f"fragments {fr[i_free]}, {fr[i_face]}")
    m, v = s["mass"], s["velocity"][:, 1]
    scab = ax & (fr == fr[i_free])
    tab.rel("scab velocity near the axis (mass-weighted) vs v0 [m/s]", float(np.sum(m[scab] * v[scab]) / np.sum(m[scab])), V0, 0.10)
    rest = ax & (fr == fr[i_face])
    tab.info("rest of the target near the axis: velocity [m/s]", float(np.sum(m[rest] * v[rest]) / np.sum(m[rest])))
    import h5py
    with h5py.File(paths[-1], "r") as f5:
        fm = float(np.sum(f5["fragments/mass"][...]))
    tab.rel("fragment table: sum of masses vs 2 pi sum m (3D masses)", fm, 2 * math.pi * float(np.sum(m[fr >= 0])), 1e-12)

    tab.section("rank invariance")
    for np_ in (2, 3):
        c = by_id(read_snapshot(list_snapshots(outs[np_], "spall")[-1]))
        same = all(np.array_equal(s[k], c[k]) for k in ("position", "velocity", "damage", "fragment"))
        tab.true(f"{np_} ranks bitwise identical to 1 rank at t_end", same)
    tab.finish()


if __name__ == "__main__":
    main()
