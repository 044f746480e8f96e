#!/usr/bin/python3
"""-partition_weight: the partition balances the work (interacting pairs), and the results do not depend on it.

Scene (written here): 2D, two bodies of the same gas at the same spacing dx = 0.01 and 300 particles each, far
apart: a compact block of 20 x 15 particles and a strip one particle thick, 300 long; warm gas (e = 1), so both
expand, 40 steps, -partition_imbalance 1.05. A partition that balances the particles puts the block on one rank
and the strip on the other: the same particles, but a block particle has up to 20 neighbours inside the kernel
support 2h = 2.6 dx and a strip particle at most 4.

Reference (independent): the interacting pairs of the two lattices at t = 0, counted here with numpy as the
ordered pairs at distance < 2.6 dx (h = 1.3 dx on both: the same density and spacing): B = 5250 in the block,
S = 1194 in the strip. Before the first neighbour rebuild the particles have moved by a fraction of dx (the
lattice distances^2 are whole numbers of dx^2, none within 0.24 dx^2 of 6.76), so the counts are exact there.
Checks (the printed values are rounded to 3 decimals: tolerance 5e-4, the rounding):
* -partition_weight particles, 2 ranks: the largest per-step pair imbalance (statistics line) is the lattice
  value 2 max(B, S) / (B + S) = 1.629, and there is no pair-triggered repartition;
* -partition_weight pairs, 2 ranks: the first rebuild repartitions on the pairs; the imbalance it prints is the
  lattice value of the load it balances, pairs + 1 per particle: 2 (B + 300) / (B + S + 600) = 1.576, and the
  partition it makes is within the target 1.05 (the issue's target, on the same load);
* the mean per-step pair imbalance of the pairs run is at most what the target allows: the steps before the
  first rebuild (and the step it follows) at the lattice value, the others at <= 1.05 (the progress lines give
  the step of the first rebuild);
* results independent of the partition: the final snapshot of 1 rank, 2 ranks (particles), 2 and 3 ranks
  (pairs), 2 ranks (both, the default) bitwise identical, every dataset (per-particle ones sorted by id) except /restart/options.
"""

import os
import re
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402
import numpy as np  # noqa: E402

from vcommon import Table, write_scene  # noqa: E402
from spall.run import run_spall  # noqa: E402
from spall.io import list_snapshots  # noqa: E402

NSTEPS = 40
SCENE = """-dim 2
-domain_lower -1,-1
-domain_upper 5,1
-bodies block,strip
-body_block_shape box
-body_block_lower 0,0
-body_block_upper 0.2,0.15
-body_block_material air
-body_block_spacing 0.01
-body_block_internal_energy 1
-body_strip_shape box
-body_strip_lower 0.5,0
-body_strip_upper 3.5,0.01
-body_strip_material air
-body_strip_spacing 0.01
-body_strip_internal_energy 1
-sph_hfact 1.3
-partition_imbalance 1.05
-ts_max_steps %d
-output_interval 0
-output_prefix pw
""" % NSTEPS

STATS = re.compile(r"statistics: .*?(\d+) rebuilds.*?interacting pairs (\S+) mean (\S+) largest")
PAIR_REPART = re.compile(r"repartition \d+: pair imbalance (\S+) > -partition_imbalance \S+, now (\S+)")


def lattice_pairs(nx, ny, r2=2.6 ** 2):
    """ordered pairs of an nx x ny square lattice (unit spacing) closer than sqrt(r2)"""
    x, y = np.meshgrid(np.arange(nx), np.arange(ny))
    p = np.c_[x.ravel(), y.ravel()].astype(float)
    d = ((p[:, None, :] - p[None, :, :]) ** 2).sum(-1)
    return int(((d < r2) & (d > 0)).sum())


def datasets(path):
    """every dataset of a snapshot but /restart/options; the per-particle ones in id order"""
    out = {}
    with h5py.File(path, "r") as fh:
        order = np.argsort(fh["particles/id"][()], kind="stable")
        n = len(order)

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name != "restart/options":
                a = np.asarray(obj[()])
                if (name.startswith("particles/") or name.startswith("restart/field_")) and a.shape[:1] == (n,):
                    a = a[order]
                out[name] = a
        fh.visititems(visit)
        for k, v in fh.attrs.items():
            out["@" + k] = np.asarray(v)
    return out


def bitwise(a, b):
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind in "OUS":
        return bool(np.all(a == b))
    return np.array_equal(np.atleast_1d(np.ascontiguousarray(a)).view(np.uint8), np.atleast_1d(np.ascontiguousarray(b)).view(np.uint8))


def main():
    tab = Table("verify_partition_weight: the partition balances the pairs; results bitwise independent of it")
    scene = write_scene("partition_weight_scene", SCENE, "pw.opts")
    B, S, npb = lattice_pairs(20, 15), lattice_pairs(300, 1), 300
    runs = {}
    for label, np_, weight in (("1 rank", 1, "pairs"), ("2 ranks particles", 2, "particles"),
                               ("2 ranks pairs", 2, "pairs"), ("3 ranks pairs", 3, "pairs"), ("2 ranks both", 2, "both")):
        _, out, _, outdir = run_spall(scene, np_, ["-partition_weight", weight, "-progress_interval", 1],
                                      tag=f"partition_weight_{np_}_{weight}")
        runs[label] = (out, list_snapshots(outdir, "pw")[-1])

    tab.section(f"lattice at t = 0: pairs block B = {B}, strip S = {S} (300 particles each)")
    out = runs["2 ranks particles"][0]
    st = STATS.search(out)
    ref = 2 * max(B, S) / (B + S)
    tab.abs("particles, 2 ranks: largest per-step pair imbalance", float(st.group(3)), ref, 5e-4)
    tab.info("particles, 2 ranks: mean per-step pair imbalance", float(st.group(2)))
    tab.eq("particles, 2 ranks: pair-triggered repartitions", len(PAIR_REPART.findall(out)), 0)

    out = runs["2 ranks pairs"][0]
    st, rp = STATS.search(out), PAIR_REPART.findall(out)
    tab.true("pairs, 2 ranks: repartitioned on the pairs", len(rp) >= 1, f"{len(rp)} pair-triggered repartitions")
    if rp:
        tab.abs("pairs, 2 ranks: first trigger, pair load (pairs + 1 per particle) max/mean",
                float(rp[0][0]), 2 * (max(B, S) + npb) / (B + S + 2 * npb), 5e-4)
        tab.le("pairs, 2 ranks: pair load after it (predicted)", float(rp[0][1]), 1.05)
    # steps before the first rebuild (the progress line's rebuild count goes from 1 to 2)
    reb = [(int(s), int(r)) for s, r in re.findall(r"step\s+(\d+)\s+t .*?rebuilds (\d+)", out)]
    r0 = reb[0][1] if reb[0][0] == 1 else 1  # the set-up's rebuild (the first step has none)
    n1 = min(s for s, r in reb if r > r0)
    bound = (n1 * ref + (NSTEPS - n1) * 1.05) / NSTEPS  # step n1 counted with the old partition: the rebuild may follow it
    tab.le(f"pairs, 2 ranks: mean per-step pair imbalance (first rebuild at step {n1})", float(st.group(2)), bound)
    tab.info("pairs, 2 ranks: largest per-step pair imbalance (the steps before the first rebuild)", float(st.group(3)), ref)

    tab.section("final snapshots bitwise equal to the 1-rank run")
    ref_ds = datasets(runs["1 rank"][1])
    tab.info("datasets and attributes compared", len(ref_ds))
    for label in ("2 ranks particles", "2 ranks pairs", "3 ranks pairs", "2 ranks both"):
        ds = datasets(runs[label][1])
        bad = sorted(k for k in set(ref_ds) | set(ds) if k not in ref_ds or k not in ds or not bitwise(ref_ds[k], ds[k]))
        tab.true(f"{label}: every dataset bitwise equal", not bad, " ".join(bad[:6]) or "all equal")
    tab.finish()


if __name__ == "__main__":
    main()
