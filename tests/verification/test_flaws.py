#!/usr/bin/python3
"""Weibull flaws in the snapshot: the /flaws table at t = 0 of a 3D scene, read
with spall.io, on 1, 2 and 3 ranks.

Model (src/damage/flaws.c): Poisson form of the Benz & Asphaug (1995)
assignment.  Each flaw index j = 1, 2, ... belongs to each of the N particles of
a body independently with probability 1/N (geometric gaps from Philox keyed by
(seed, body, global id)); a particle holds its indices up to M = the largest
first index of the body, so every particle holds at least one; thresholds
eps_j = (j/(kV))^(1/m), V = the body volume (sum of particle volumes, 3D).

Scene: a basalt-like sphere (radius 10 mm, hcp lattice, spacing 0.7 mm,
17 560 particles) and a box (1 200 particles) of the same damage material,
plus a box (800 particles) of an undamaged material; Weibull k = 5e34 m^-3, m = 8.5 (Benz &
Asphaug 1994 basalt, Icarus 107, 98-116); one step (-ts_max_steps 1), the t = 0
snapshot is analysed.

Checks (tolerances):
* ranks: for every owner id the set of thresholds is bitwise identical on 2 and
  3 ranks to 1 rank (exactly 0: the flaws are a function of (seed, body, id));
  the number of flaws and the flaw_count, flaw_next fields likewise;
* per owner: number of flaws == flaw_count (exact); thresholds strictly
  increasing per owner; every owner is a particle of a damage material and
  particles of the undamaged material have flaw_count 0 and no flaw;
* thresholds are (j/(kV))^(1/m) with integer j: j = kV eps^m is within 1e-9 j
  of an integer (the round trip of a double pow costs ~m ulp ~ 1e-15 relative),
  flaw_next at t = 0 == the smallest j of the particle, the largest j == M ==
  max(flaw_next) of the body;
* statistics per damage body (V = sum of m/rho at t = 0):
  - count of thresholds below eps vs lambda = kV eps^m for lambda = 3 ... 3e4
    (rows with lambda > M/2 skipped: the count is truncated at M):
    |count - lambda| < 4 sqrt(lambda) + 1 (Binomial(N lambda, 1/N); false-failure
    probability of each row <= 3e-4 (Poisson tail, computed and printed; the rows
    are nested, the union bound over all rows and bodies is printed);
  - every particle holds >= 1 flaw;
  - |T - (N + M - mean first index)| < 4 sqrt(M - mean f + 1) + 1, T the total
    (conditional on the first indices, n_tot - 1 ~ Binomial(M - f, 1/N));
  - coupon collector: T/N - (ln N + gamma) within the 5e-5 and 1 - 5e-5
    quantiles of a Gumbel variable minus gamma, [-2.87, +9.33] (M/N -> ln N + G).
"""

import math
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from vcommon import Table, write_scene  # noqa: E402
from spall.run import run_spall  # noqa: E402
from spall.io import read_snapshot, list_snapshots, read_flaws  # noqa: E402

WK, WM = 5e34, 8.5
RANKS = (1, 2, 3)
LAMBDAS = (3, 10, 30, 100, 300, 1e3, 3e3, 1e4, 3e4)
GAMMA = 0.5772156649015329
BODIES = ("ball", "slab", "plate")
DAMAGE_BODIES = ("ball", "slab")

SCENE = f"""-dim 3
-domain_lower -0.012,-0.012,-0.012
-domain_upper 0.012,0.012,0.03
-domain_bc_x open
-domain_bc_y open
-domain_bc_z open
-bodies {",".join(BODIES)}
-material_rock_eos_type linear
-material_rock_eos_rho0 2700
-material_rock_eos_c0 3144
-material_rock_strength_type elastic
-material_rock_shear_modulus 22.7e9
-material_rock_damage_type grady_kipp
-material_rock_weibull_k {WK}
-material_rock_weibull_m {WM}
-material_metal_eos_type linear
-material_metal_eos_rho0 7900
-material_metal_eos_c0 4570
-material_metal_strength_type elastic
-material_metal_shear_modulus 77e9
-body_ball_shape sphere
-body_ball_center 0,0,0
-body_ball_radius 0.01
-body_ball_lattice hcp
-body_ball_spacing 0.0007
-body_ball_material rock
-body_slab_shape box
-body_slab_lower -0.01,-0.01,0.0125
-body_slab_upper 0.01,0.01,0.0155
-body_slab_spacing 0.001
-body_slab_material rock
-body_plate_shape box
-body_plate_lower -0.01,-0.01,0.02
-body_plate_upper 0.01,0.01,0.022
-body_plate_spacing 0.001
-body_plate_material metal
-ts_max_steps 1
-output_interval 0
-output_prefix flaws
-progress_interval 0
"""


def poisson_tail(lam):
    b = 4 * math.sqrt(lam) + 1
    tot = 0.0
    for x in range(0, int(lam + 20 * math.sqrt(lam) + 50)):
        if abs(x - lam) >= b:
            tot += math.exp(x * math.log(lam) - lam - math.lgamma(x + 1))
    return tot


def load(path):
    s = read_snapshot(path)
    own, thr = read_flaws(path)  # by owner, then threshold
    return s, thr, own


def main():
    tab = Table("verify_flaws: Weibull flaw table of the t = 0 snapshot, 1/2/3 ranks")
    scene = write_scene("flaws_scene", SCENE, "flaws.opts")
    runs = {}
    for n in RANKS:
        _, _, _, outdir = run_spall(scene, n, [], tag=f"flaws_{n}", timeout=300)
        runs[n] = load(list_snapshots(outdir, "flaws")[0])
    s1, thr1, own1 = runs[1]
    ids, body = s1["id"], s1["body"]
    tab.section(f"rank invariance: {len(ids)} particles, {len(thr1)} flaws")
    for n in RANKS[1:]:
        s, thr, own = runs[n]
        tab.eq(f"{n} ranks: number of flaws", len(thr), len(thr1))
        same = len(thr) == len(thr1) and np.array_equal(own, own1) and np.array_equal(thr.view(np.uint64), thr1.view(np.uint64))
        tab.true(f"{n} ranks: (owner, threshold) table bitwise identical", same)
        tab.true(f"{n} ranks: flaw_count, flaw_next identical", np.array_equal(s["flaw_count"], s1["flaw_count"])
                 and np.array_equal(s["flaw_next"], s1["flaw_next"]) and np.array_equal(s["id"], ids))

    tab.section("table consistency (1 rank)")
    cnt = s1["flaw_count"]
    uo, counts = np.unique(own1, return_counts=True)
    idx = np.searchsorted(ids, uo)
    tab.true("every owner is a particle id", bool(np.all(ids[idx] == uo)))
    tab.true("flaws per owner == flaw_count (all particles)",
             bool(np.array_equal(counts, cnt[idx])) and int(cnt.sum()) == len(thr1))
    plate = body == BODIES.index("plate")
    tab.eq("undamaged material: particles with flaws", int(np.sum(cnt[plate] > 0)), 0)
    tab.eq("undamaged material: owners in the table", int(np.isin(uo, ids[plate]).sum()), 0)
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    incr = np.ones(len(thr1), bool)
    incr[starts] = False
    tab.true("thresholds strictly increasing per owner", bool(np.all(np.diff(thr1)[incr[1:]] > 0)))

    union = 0.0
    for bname in DAMAGE_BODIES:
        b = BODIES.index(bname)
        sel = body == b
        N = int(sel.sum())
        V = float(np.sum(s1["mass"][sel] / s1["density"][sel]))
        kV = WK * V
        bowners = np.isin(own1, ids[sel])
        th = thr1[bowners]
        ow = own1[bowners]
        j = kV * th ** WM
        jr = np.rint(j)
        tab.section(f"body {bname}: N = {N}, V = {V:.5e} m^3, kV = {kV:.4e}, {len(th)} flaws")
        tab.le("max |j - round(j)| / j, j = kV eps^m", float(np.max(np.abs(j - jr) / jr)), 1e-9)
        tab.le("max rel. |eps - (round(j)/kV)^(1/m)|", float(np.max(np.abs(th - (jr / kV) ** (1 / WM)) / th)), 1e-14)
        fo = np.searchsorted(ow, ids[sel])            # first row of each particle (table sorted by owner, thr)
        tab.true("flaw_next (t = 0) == smallest index of each particle", bool(np.array_equal(jr[fo].astype(np.int64), s1["flaw_next"][sel])))
        M = int(np.max(s1["flaw_next"][sel]))
        tab.eq("largest index == M = max flaw_next", int(jr.max()), M)
        for lam in LAMBDAS:
            if lam > 0.5 * M:  # the count is Binomial(N lambda, 1/N) only for lambda <= M
                continue
            eps = (lam / kV) ** (1 / WM)
            c = int(np.sum(th < eps))
            pf = poisson_tail(lam)
            union += pf
            tab.abs(f"flaws below eps = {eps:.4e} vs kV eps^m (P_false {pf:.1e})", c, lam, 4 * math.sqrt(lam) + 1)
        ncnt = cnt[sel]
        tab.le("every particle holds >= 1 flaw: 1 <= min n_tot", 1, int(ncnt.min()))
        T = int(ncnt.sum())
        fbar = float(np.mean(s1["flaw_next"][sel]))
        ref = N + M - fbar
        tab.abs("total T vs N + M - mean first index", T, ref, 4 * math.sqrt(M - fbar + 1) + 1)
        dev = T / N - (math.log(N) + GAMMA)
        tab.info("mean flaws per particle, ln N + gamma", T / N, math.log(N) + GAMMA)
        tab.le("T/N - (ln N + gamma) >= Gumbel 5e-5 quantile - gamma", -math.log(-math.log(5e-5)) - GAMMA, dev)
        tab.le("T/N - (ln N + gamma) <= Gumbel 1-5e-5 quantile - gamma", dev, -math.log(-math.log(1 - 5e-5)) - GAMMA)
    tab.info("union bound of the false-failure probabilities of the count rows", union)
    tab.finish()


if __name__ == "__main__":
    main()
