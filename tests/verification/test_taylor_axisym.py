#!/usr/bin/python3
"""Taylor bar in 2D axisymmetric geometry: OFHC copper onto a rigid wall against the converged answer of the same
material model, computed independently, and (printed) against the experiment.

References:
* the converged finite-element answer of the same model (Johnson-Cook 1983 constants with the consistent plastic
  strain rate, Mie-Grueneisen, Coulomb wall friction 0.3): tests/verification/fem_taylor.py, an independent 2D
  axisymmetric Lagrangian code (HEMP-style quadrilaterals: Wilkins 1964, Methods Comput. Phys. 3; Wilkins &
  Guinan 1973, J. Appl. Phys. 44, 1200), mesh-converged by Richardson extrapolation on 8x27 ... 32x107 zones:
  Lf = 20.767, 19.958, 17.649 mm (+-0.004, 0.012, 0.007) and Df = 9.826, 10.335, 12.322 mm (+-0.06, 0.08, 0.15)
  at 130, 146, 190 m/s (examples/taylor_bar/README.md, "Independent finite-element reference");
* the OFHC copper Taylor tests of Johnson & Cook (1983), Proc. 7th Int. Symp. on Ballistics, The Hague, 541-547,
  as quoted by Zerilli & Armstrong (1987), J. Appl. Phys. 61, 1816-1825: D0 = 7.62 mm, L0 = 25.4 mm; v = 130, 146,
  190 m/s give Lf = 19.56, 18.69, 16.21 mm and impact-face Df = 9.91, 10.67, 13.56 mm.  The JC 1983 model itself,
  converged, is +6.2, +6.8, +8.9 % long against them (the FE above): a bias of the material model (its rate term
  extrapolated beyond the strain rates it was fitted at; README "One-factor study"), not of the numerics, so the
  experiment is printed, not asserted.  (Until 2026-12-22 this test asserted Lf within 3 % of the experiment; that
  was met only with the lagged plastic strain rate, a scheme that does not converge in dt and is 5.5 % short of
  the converged model: README.)

Scene: examples/taylor_bar/taylor_axi.opts, the same bar, material, wall (contact, friction 0.3) and numerics
as the 3D quarter model of test_taylor_bar.py (AV alpha 0.5, beta 1, bulk switch, h = 1.3 dx, Courant 0.3), in
the (r, z) plane: -geometry axisymmetric, axis = the lower x face.  N = 32 particles across the diameter (16 per
radius, 1712 particles), 2 ranks, to t = 80 us.  Measurements: Lf = max z - min z + dz, Df = 2 (max r of the
lowest layer + dx/2) (particle centres plus half a cell; exactly L0 and D0 at t = 0; fem_taylor.py measures Df
over the material layer of the same height).

Checks:
* t = 0: Lf and Df equal L0 and D0 (1e-9);
* the bar stopped: min_t KE/KE0 < 1 %;
* Lf within 1.5 % of the FE answer: measured -0.44, -0.76, -0.89 % at 130, 146, 190 m/s (2026-12-22); the FE's uncertainty is
  <= 0.1 %, Spall's own change from N = 16 to 64 is <= 0.6 %; the lagged rate (-5.5 %) fails it;
* Df within 5 % of the FE answer: measured +2.6, +3.6, +2.2 %; Df moves by ~4 % from N = 32 to 64 in Spall and by 0.4 %
  between the two finest FE meshes, and the two codes' face layers are equivalent, not identical;
* mass bitwise constant; total energy max_t |E - E0|/E0 <= 2.5e-3.  Here the energy error is dominated by the
  pairs with the images across the axis, which are not exactly conservative (test_axisymmetric.py D: a
  discretisation error of second order in dx): measured 5.0-5.4e-3 at N = 16 and 0.73-1.15e-3 at N = 32 (a
  factor 4.6-6.9), against 1.2e-4 in the 3D model, whose bound (2.5e-4) covers the time-integration error
  only.  2.5e-3 is about twice the worst value at N = 32.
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
from spall.metrics import TAYLOR_FEM  # noqa: E402

SCENE = os.path.join(_HERE, "..", "..", "examples", "taylor_bar", "taylor_axi.opts")
D0, L0 = 7.62e-3, 25.4e-3
EXPERIMENT = {130: (19.56e-3, 9.91e-3), 146: (18.69e-3, 10.67e-3), 190: (16.21e-3, 13.56e-3)}
FEM = {v: TAYLOR_FEM[(v, "mu0.3")] for v in (130, 146, 190)}  # fem_taylor.py, Coulomb wall 0.3, converged
N = 32
LF_TOL, DF_TOL, KE_STOP, ENERGY_BOUND = 0.015, 0.05, 0.01, 2.5e-3


def shape(s, dx, dz):
    x = s["position"]
    z = x[:, 1]
    face = z < z.min() + dx
    return z.max() - z.min() + dz, 2 * (x[face, 0].max() + 0.5 * dx)


def main():
    tab = Table("verify_taylor_axisym: OFHC copper Taylor bar, 2D axisymmetric, vs the converged FE answer of the same model")
    dx = D0 / N
    dz = L0 / round(L0 / dx)
    for v in (130, 146, 190):
        Lexp, Dexp = EXPERIMENT[v]
        Lfem, Dfem = FEM[v]
        _, _, _, d = run_spall(SCENE, 2, ["-body_bar_spacing", dx, "-body_bar_velocity", f"0,-{v}",
                                          "-output_interval", 4e-5, "-progress_interval", 0],
                               tag=f"taylor_axi_N{N}_v{v}", timeout=1200)
        paths = list_snapshots(d, "taylor")
        s0, s1 = read_snapshot(paths[0]), read_snapshot(paths[-1])
        diag = read_diagnostics(os.path.join(d, "taylor_diagnostics.csv"))
        lf0, df0 = shape(s0, dx, dz)
        lf, df = shape(s1, dx, dz)
        ke = diag["kinetic_energy"]
        tab.section(f"v = {v} m/s, N = {N} ({len(s0['id'])} particles in the (r, z) plane), t_end = {s1['time'] * 1e6:.0f} us")
        tab.rel("t = 0: Lf of the lattice (mm) vs L0", 1e3 * lf0, 25.4, 1e-9)
        tab.rel("t = 0: Df of the lattice (mm) vs D0", 1e3 * df0, 7.62, 1e-9)
        tab.lt("min_t KE(t)/KE(0) (bar stopped)", float(ke.min() / ke[0]), KE_STOP)
        tab.rel("final length Lf (mm) vs the FE answer (fem_taylor.py)", 1e3 * lf, 1e3 * Lfem, LF_TOL)
        tab.rel("impact-face diameter Df (mm) vs the FE answer", 1e3 * df, 1e3 * Dfem, DF_TOL)
        tab.info(f"Lf vs the experiment (mm; the FE answer: {(Lfem / Lexp - 1) * 100:+.1f} %)", 1e3 * lf, 1e3 * Lexp)
        tab.info(f"Df vs the experiment (mm; the FE answer: {(Dfem / Dexp - 1) * 100:+.1f} %)", 1e3 * df, 1e3 * Dexp)
        tab.info("max plastic strain", float(s1["plastic_strain"].max()))
        tab.eq("CSV mass: max |M(t) - M(0)| (bitwise)", float(np.max(np.abs(diag["mass"] - diag["mass"][0]))), 0.0)
        E = diag["total_energy"]
        tab.le("max_t |E(t) - E(0)| / E(0)", float(np.max(np.abs(E - E[0])) / E[0]), ENERGY_BOUND)
    tab.finish()


if __name__ == "__main__":
    main()
