#!/usr/bin/python3
"""The corrected momentum on the axisymmetric Taylor bar (-geometry axisymmetric -sph_kernel_correction
-sph_kernel_correction_momentum): the run that blew up must reach its end with the energy error and the heating of
the uncorrected run.

Scene: examples/taylor_bar/taylor_axi.opts (OFHC copper, Johnson-Cook, Mie-Grueneisen, D0 = 7.62 mm, L0 = 25.4 mm,
190 m/s onto a rigid wall with friction 0.3, h = 1.3 dx, Courant 0.3) at N = D0/dx = 12 (240 rings), to t = 80 us.
Before the axis guard of Lm (src/sph/rates_solid_impl.h, SpallSPHCorrection: Lm = I/g for r < h, blended into the
corrected Lm up to r = 2h) this run stopped at t = 3.4 us on an invalid state (density -4.7e6, e = 5.5e13 J/kg,
total energy error 27); at N = 16 it reached e = 9e18 J/kg and the time-step floor at t = 3.5 us.  The runaway
started at the axis particle of the impact corner and travelled up the axis column.

Checks (the uncorrected run, -sph_kernel_correction 0, is run here as the reference):
1. the corrected run reaches t = 80 us;
2. no particle's specific internal energy above c_v (T_melt - T_room) = 383 J/kg/K x (1356 - 294) K = 4.07e5 J/kg
   (share/materials/copper.opts: the Johnson-Cook data), the heat that would melt the copper from room
   temperature: a 190 m/s bar carries v^2/2 = 1.8e4 J/kg, and the plastic work at the impact corner heats it to
   measured 1.86e5 (uncorrected) and 1.44e5 J/kg (corrected);
3. max_t |E - E0| / E0 of the corrected run at most 2x that of the uncorrected run: in both the error is the
   discretisation error of the pairs with the images across the axis (test_axisymmetric.py D,
   test_kernel_correction_axisym.py 4), of the same kind with and without the correction; measured 1.26e-2 against
   1.62e-2 (ratio 0.78) at N = 12 and 6.8e-3 against 5.3e-3 (1.29) at N = 16, so 2x leaves room for the resolution
   dependence of that ratio (the run before the fix: 27);
4. the bar stopped: min_t KE/KE0 < 1 % (as in test_taylor_axisym.py);
5. rank invariance: 2 ranks against 1, bitwise, at t = 80 us (3500 steps through the contact, the plastic front
   and the axis guard).
Printed, not asserted: Lf and Df against the converged finite-element answer of the same model (fem_taylor.py,
17.649 and 12.322 mm; spall.metrics.TAYLOR_FEM) and the experiment (Johnson & Cook 1983 as quoted by Zerilli &
Armstrong 1987, 16.21 and 13.56 mm).  Against the FE answer the corrected momentum is the more accurate: at
N = 16 (docs/accuracy.md section 12) Lf -0.65 % against -1.45 % uncorrected (-0.52 % with Wendland C2), Df +1.4 %
against -2.3 %.  (With the lagged rate of the former default it had looked 1.8-2x worse, because that scheme's Lf
was itself 5.5 % short of the converged model and happened to lie near the experiment.)
"""
import os
import sys

sys.dont_write_bytecode = True
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)

import numpy as np  # noqa: E402

from vcommon import Table  # noqa: E402
from spall.run import run_spall  # noqa: E402
from spall.io import read_snapshot, list_snapshots, read_diagnostics  # noqa: E402

SCENE = os.path.join(_HERE, "..", "..", "examples", "taylor_bar", "taylor_axi.opts")
D0, L0, N, T_END = 7.62e-3, 25.4e-3, 12, 8e-5
LF_EXP, DF_EXP = 16.21e-3, 13.56e-3  # experiment (printed in the labels; the FE answer is the printed reference)
E_MELT = 383.0 * (1356.0 - 294.0)  # c_v (T_melt - T_room), J/kg
ENERGY_RATIO_MAX = 2.0
KE_STOP = 0.01
CORR = ["-sph_kernel_correction", 1, "-sph_kernel_correction_momentum", 1]


def shape(s, dx, dz):
    x = s["position"]
    z = x[:, 1]
    face = z < z.min() + dx
    return z.max() - z.min() + dz, 2 * (x[face, 0].max() + 0.5 * dx)


def run(tag, corr, np_=1):
    dx = D0 / N
    _, _, _, d = run_spall(SCENE, np_, ["-body_bar_spacing", dx, "-ts_max_time", T_END, "-output_interval", T_END,
                                        "-progress_interval", 0] + corr, tag=f"kcaxi_taylor_{tag}", timeout=600)
    paths = list_snapshots(d, "taylor")
    return read_snapshot(paths[-1]), read_diagnostics(os.path.join(d, "taylor_diagnostics.csv"))


def main():
    tab = Table("verify_kernel_correction_axisym_taylor: corrected momentum on the axisymmetric Taylor bar, N = 12")
    dx = D0 / N
    dz = L0 / round(L0 / dx)
    res = {}
    for lab, corr in (("corrected", CORR), ("uncorrected", ["-sph_kernel_correction", 0])):
        s, d = run(lab, corr)
        E, ke = d["total_energy"], d["kinetic_energy"]
        lf, df = shape(s, dx, dz)
        res[lab] = dict(s=s, t=float(s["time"]), dE=float(np.max(np.abs(E - E[0])) / E[0]), emax=float(s["internal_energy"].max()),
                        ke=float(ke.min() / ke[0]), lf=lf, df=df, steps=int(s["step"]))
    c, u = res["corrected"], res["uncorrected"]
    tab.section(f"1-4. {len(c['s']['id'])} rings, t_end = {T_END * 1e6:.0f} us; the uncorrected run as the reference")
    tab.rel("corrected run: final time (us)", 1e6 * c["t"], 1e6 * T_END, 1e-9)
    tab.info("steps corrected / uncorrected", c["steps"], u["steps"])
    tab.le("corrected: max e (J/kg) vs c_v (T_melt - T_room)", c["emax"], E_MELT)
    tab.info("uncorrected: max e (J/kg)", u["emax"])
    tab.info("uncorrected: max_t |E - E0| / E0", u["dE"])
    tab.info("corrected: max_t |E - E0| / E0", c["dE"])
    tab.le("energy error ratio corrected / uncorrected", c["dE"] / u["dE"], ENERGY_RATIO_MAX)
    tab.lt("corrected: min_t KE(t)/KE(0) (bar stopped)", c["ke"], KE_STOP)
    for lab in ("corrected", "uncorrected"):
        r = res[lab]
        tab.info(f"{lab}: Lf (mm) vs the FE answer 17.649 (experiment 16.21)", 1e3 * r["lf"], 17.649)
        tab.info(f"{lab}: Df (mm) vs the FE answer 12.322 (experiment 13.56)", 1e3 * r["df"], 12.322)

    tab.section("5. rank invariance of the corrected run: 2 ranks vs 1 at t_end")
    s2, _ = run("corrected_np2", CORR, np_=2)
    s1 = c["s"]
    tab.true("same ids", np.array_equal(s2["id"], s1["id"]))
    for fld in ("position", "velocity", "density", "internal_energy", "deviatoric_stress"):
        tab.eq(f"2 ranks: max |d {fld}|", float(np.max(np.abs(s2[fld] - s1[fld]))), 0.0)
    tab.finish()


if __name__ == "__main__":
    main()
