#!/usr/bin/python3
"""Taylor bar: OFHC copper onto a rigid wall, 3D quarter model, against the converged answer of the same material
model computed independently, and (printed) against the experiment (Johnson & Cook 1983).

References:
* the converged finite-element answer of the same model (Johnson-Cook 1983 constants with the consistent plastic
  strain rate, Mie-Grueneisen, Coulomb wall friction 0.3): tests/verification/fem_taylor.py (independent 2D
  axisymmetric Lagrangian code, HEMP-style: Wilkins 1964; Wilkins & Guinan 1973, J. Appl. Phys. 44, 1200),
  mesh-converged: Lf = 20.767, 19.958, 17.649 mm and Df = 9.826, 10.335, 12.322 mm at 130, 146, 190 m/s
  (examples/taylor_bar/README.md, "Independent finite-element reference"; spall.metrics.TAYLOR_FEM);
* the OFHC copper Taylor tests of Johnson, G. R. & Cook, W. H. (1983), A constitutive model and data for
  metals subjected to large strains, high strain rates and high temperatures, Proc. 7th Int. Symp. on Ballistics,
  The Hague, 541-547, as quoted by Zerilli, F. J. & Armstrong, R. W. (1987), Dislocation-mechanics-based
  constitutive relations for material dynamics calculations, J. Appl. Phys. 61, 1816-1825: D0 = 7.62 mm, L0 = 25.4
  mm; v = 130, 146, 190 m/s give Lf = 19.56, 18.69, 16.21 mm and impact-face Df = 9.91, 10.67, 13.56 mm.  The
  converged JC 1983 model is +6.2, +6.8, +8.9 % long against them (a bias of the material model, README "One-factor
  study"), so the experiment is printed, not asserted.  Until 2026-12-22 this test asserted Lf within 3 % of the
  experiment, met only with the lagged plastic strain rate (a scheme that does not converge in dt).
Material: share/materials/copper.opts (Mie-Grueneisen + Johnson-Cook: Steinberg 1996, LLNL report UCRL-MA-106439,
and Johnson & Cook 1983; rho0 = 8930 kg/m^3 there, the Taylor-test data quote 8920 for the bars: 0.1 % less mass,
negligible at these tolerances).

Runs (2 ranks, ~6 min in all on 2 idle cores): the quarter model of examples/taylor_bar/make_scene.py with its
defaults (README.md "Setting"): one cylinder body straddling the symmetry planes x = 0, y = 0 (its lattice is
clipped there), contact wall z = 0 (-domain_bc_z_lower wall, default -wall_penalty 0.01) with Coulomb friction
-contact_friction 0.3 (copper on steel, README), bulk viscosity switch (-sph_av_switch bulk), AV alpha 0.5,
beta 1, h = 1.3 dx, Courant 0.3; Johnson-Cook rate term on the plastic strain rate of the step (the default
-material_copper_strain_rate_measure consistent); N = 16 particles across the diameter (2756 particles in the
quarter, 8 across the radius: half the resolution of test_taylor_axisym.py), the three speeds, to t = 80 us.
Measurements (examples/taylor_bar/measure.py, half-cell correction for particle centres): Lf = max z - min z + dz,
Df = caliper width of the lowest layer + dx.

Checks:
* the clipped cylinder holds the lattice points of the quarter disc (make_scene.n_particles: 2756 at N = 16);
* t = 0: Lf and Df of the lattice equal L0 and D0 (the measurement has no bias at t = 0);
* the bar stopped: min_t KE(t)/KE(0) < 1 % (the brief's criterion);
* Lf within 3 % and Df within 8 % of the FE answer at each speed (the issue's tolerances for the Taylor bar, now
  against the converged model): measured (2026-12-22) Lf -1.1, -1.4, -2.1 %, Df +4.7, +5.1, +6.6 % (130, 146,
  190 m/s); the axisymmetric test at twice this resolution holds 1.5 % and 5 %;
* mass: the diagnostics mass column is bitwise constant;
* total energy (kinetic + internal; the rigid wall is at rest and does no work, the friction heat goes to the
  particle): max_t |E - E0|/E0 <= 2.5e-4.  Measured 1.2e-4, 1.2e-4, 1.3e-4 (lagged rate); the bound is ~2x the
  worst (RK2 time-integration error, mostly at the impact).
"""
import os
import sys

sys.dont_write_bytecode = True
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
sys.path.insert(0, os.path.join(_HERE, "..", "..", "examples", "taylor_bar"))

import numpy as np  # noqa: E402

from vcommon import Table  # noqa: E402
from spall.run import run_spall, fresh_dir  # noqa: E402
from spall.io import read_diagnostics  # noqa: E402
from spall.metrics import TAYLOR_FEM  # noqa: E402
import make_scene  # noqa: E402
import measure  # noqa: E402

N = 16
T_END = 80e-6
LF_TOL = 0.03    # issue tolerance for Lf, against the converged FE answer of the same model (fem_taylor.py)
DF_TOL = 0.08    # issue tolerance for Df, against the same
KE_STOP = 0.01   # brief: the bar has stopped when KE < ~1 % of the initial
ENERGY_BOUND = 2.5e-4


def main():
    tab = Table("verify_taylor_bar: OFHC copper Taylor bar, 3D quarter, vs the converged FE answer of the same model")
    for v in (130, 146, 190):
        Lexp, Dexp = measure.EXPERIMENT[v]
        Lfem, Dfem = TAYLOR_FEM[(v, "mu0.3")]
        scene = os.path.join(fresh_dir(f"taylor_scene_{v}", create=True), "taylor.opts")
        with open(scene, "w") as fh:
            fh.write(make_scene.scene(N, v, t_end=T_END, out_interval=20e-6))
        _, _, _, outdir = run_spall(scene, 2, ["-progress_interval", 0], tag=f"taylor_N{N}_v{v}", timeout=900)
        r = measure.analyse(outdir, N)
        diag = read_diagnostics(os.path.join(outdir, "taylor_diagnostics.csv"))
        tab.section(f"v = {v} m/s, N = {N} ({r['n']} particles, quarter model), t_end = {r['t_end'] * 1e6:.0f} us, "
                    f"wall friction {make_scene.MU}, bulk AV switch")
        tab.eq("particles of the clipped cylinder vs lattice points of the quarter disc", r["n"], make_scene.n_particles(N))
        tab.rel("t = 0: Lf of the lattice (mm) vs L0", 1e3 * r["Lf0"], 25.4, 1e-9)
        tab.rel("t = 0: Df of the lattice (mm) vs D0", 1e3 * r["Df0"], 7.62, 1e-9)
        tab.lt("min_t KE(t)/KE(0) (bar stopped)", r["ke_min"], KE_STOP)
        tab.info("time KE first < 1 % of KE(0) (us)", 1e6 * r["t_stop"])
        tab.info("KE(t_end)/KE(0) (elastic rebound after the stop)", r["ke_final"])
        tab.rel("final length Lf (mm) vs the FE answer (fem_taylor.py)", 1e3 * r["Lf"], 1e3 * Lfem, LF_TOL)
        tab.rel("impact-face diameter Df, caliper (mm) vs the FE answer", 1e3 * r["Df"], 1e3 * Dfem, DF_TOL)
        tab.info(f"Lf vs the experiment (mm; the FE answer: {(Lfem / Lexp - 1) * 100:+.1f} %)", 1e3 * r["Lf"], 1e3 * Lexp)
        tab.info(f"Df vs the experiment (mm; the FE answer: {(Dfem / Dexp - 1) * 100:+.1f} %)", 1e3 * r["Df"], 1e3 * Dexp)
        tab.info("Df from the largest radial distance (mm, biased +8 % at t=0)", 1e3 * r["Df_radial"], 1e3 * Dexp)
        tab.info("max plastic strain", r["eps_max"])
        tab.eq("CSV mass: max |M(t) - M(0)| (bitwise)", float(np.max(np.abs(diag["mass"] - diag["mass"][0]))), 0.0)
        E = diag["total_energy"]
        tab.le("max_t |E(t) - E(0)| / E(0)", float(np.max(np.abs(E - E[0])) / E[0]), ENERGY_BOUND)
    tab.finish()


if __name__ == "__main__":
    main()
