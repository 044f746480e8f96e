#!/usr/bin/python3
"""Checkpoint/restart: a run continued from any snapshot is the uninterrupted run, bit for bit, on any number
of ranks.

Reference: the uninterrupted run itself (an independent computation of the same trajectory).  Tolerance:
exactly zero.  Spall's results do not depend on the number of ranks (pair sums in global-id order, exact
global minima), and every snapshot is a synchronisation point of the run (a rebuild, which wraps periodic
coordinates and reflects at mirror walls, and a TSRestartStep, which drops the FSAL stage), which a restart
repeats from the file; every particle field and the rest of the state (step, time, next dt, output schedule,
flaw keys, counters) are stored in full precision.  So nothing may differ, not even in the last bit.

Scenes (small, written by this script):
* gas: a 1D periodic shock tube moving at 0.5 (250 particles, particles cross the periodic boundary), with
  the default integrator rk2a and with the FSAL scheme -ts_rk_type 5dp, to t = 0.3 (snapshots every 0.05);
* solid: the Taylor bar of examples/taylor_bar/make_scene.py at N = 8 (351 particles, Johnson-Cook
  plasticity with radial return, symmetry planes, the contact wall with Coulomb friction), to 20 us;
* damage: the rod of test_damage_ranks.py pulled apart by two grips (384 particles, Grady-Kipp flaws
  activating, fragments at every snapshot), to 8 us.
Each runs uninterrupted on 2 ranks; a copy of its output directory is then continued from its middle
snapshot with -restart on 3 ranks and on 1 rank.  Checks: every dataset of /particles (sorted by id), the
/flaws table (sorted), /fragments, and the root attributes time/step/nparticles of every later snapshot are
identical to the uninterrupted run's; the diagnostics CSV, the XDMF index and the fragment CSV files are
byte-identical; the restarted run reports the same number of rebuilds; no temporary file is left.
Also: `-restart <file>` alone (no scene: the options come from the snapshot) into another directory gives
the same final snapshot and CSV, and an XDMF whose earlier entries point at the original snapshots; a
restart from the final snapshot has nothing to do (exit 0, nothing rewritten) unless -ts_max_time is raised.
And: an EOS warning printed before the restart snapshot is not printed again after it, and the end summary's
count of out-of-range EOS evaluations equals the uninterrupted run's (1D plates colliding at 32 km/s).
"""

import os
import shutil
import sys
import xml.etree.ElementTree as ET

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "taylor_bar"))

import h5py  # noqa: E402
import numpy as np  # noqa: E402

from vcommon import Table, write_scene  # noqa: E402
from spall.run import run_spall, fresh_dir, parse_done_line  # noqa: E402
from spall.io import read_snapshot, list_snapshots  # noqa: E402

PLATE_MG = ["-dim", 1, "-domain_lower", -0.02, "-domain_upper", 0.02, "-domain_bc_x", "open", "-bodies", "a,b",
            "-body_a_shape", "box", "-body_a_lower", -0.01, "-body_a_upper", 0, "-body_a_spacing", 1e-4,
            "-body_b_shape", "box", "-body_b_lower", 0, "-body_b_upper", 0.01, "-body_b_spacing", 1e-4,
            "-progress_interval", 0, "-output_prefix", "plate",
            "-material_alu_eos_type", "mie_gruneisen", "-material_alu_eos_rho0", 2703, "-material_alu_eos_c0", 5240,
            "-material_alu_eos_s", 1.4, "-material_alu_eos_gamma0", 1.97, "-material_alu_density", 2703,
            "-body_a_material", "alu", "-body_b_material", "alu", "-body_a_velocity", 16000, "-body_b_velocity", -16000]
os.environ.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")  # idle ranks yield the core: the machine may be shared

GAS = """-dim 1
-domain_lower 0
-domain_upper 1
-domain_bc_x periodic
-bodies a,b
-body_a_shape box
-body_a_lower 0
-body_a_upper 0.5
-body_a_material air
-body_a_spacing 0.0025
-body_a_density 1
-body_a_pressure 1
-body_a_velocity 0.5
-body_b_shape box
-body_b_lower 0.5
-body_b_upper 1
-body_b_material air
-body_b_spacing 0.01
-body_b_density 0.25
-body_b_pressure 0.1
-body_b_velocity 0.5
-sph_hfact 1.5
-sph_ac_alpha 1
-ts_max_time 0.3
-output_interval 0.05
-output_prefix gas
-progress_interval 0
"""


def gas_scene():
    return write_scene("restart_gas_scene", GAS)


def taylor_scene():
    import make_scene
    return write_scene("restart_taylor_scene", make_scene.scene(8, 190, t_end=20e-6, out_interval=5e-6, outdir="unused")
                       + "\n-progress_interval 0\n")


def rod_scene():
    import test_damage_ranks
    return write_scene("restart_rod_scene", test_damage_ranks.SCENE.replace("-ts_max_time 10e-6", "-ts_max_time 8e-6"))


def tables(path):
    """/flaws sorted by (owner, threshold) and the /fragments datasets of a snapshot"""
    out = {}
    with h5py.File(path, "r") as fh:
        if "flaws" in fh:
            thr = np.asarray(fh["flaws/threshold"][()]).ravel()
            own = np.asarray(fh["flaws/owner"][()]).ravel()
            o = np.lexsort((thr, own))
            out["flaws/owner"], out["flaws/threshold"] = own[o], thr[o]
        if "fragments" in fh:
            for k in fh["fragments"]:
                out["fragments/" + k] = np.asarray(fh["fragments/" + k][()])
        for k in ("time", "step", "nparticles"):
            out["@" + k] = np.asarray(fh.attrs[k])
    return out


def snapshot_differences(pa, pb):
    """names of the datasets (and attributes) of two snapshots that are not bitwise equal"""
    a, b = read_snapshot(pa), read_snapshot(pb)
    bad = []
    for k, v in a.items():
        if isinstance(v, np.ndarray):
            w = b.get(k)
            if w is None or w.shape != v.shape or w.dtype != v.dtype or not np.array_equal(v.view(np.uint8), np.ascontiguousarray(w).view(np.uint8)):
                bad.append(k)
    bad += [k for k in b if isinstance(b[k], np.ndarray) and k not in a]
    ta, tb = tables(pa), tables(pb)
    for k in set(ta) | set(tb):
        if k not in ta or k not in tb or ta[k].shape != tb[k].shape or not np.array_equal(ta[k], tb[k]):
            bad.append(k)
    return bad, len([k for k, v in a.items() if isinstance(v, np.ndarray)]) + len(ta)


def file_bytes(path):
    with open(path, "rb") as fh:
        return fh.read()


def same_output(tab, label, ref, new, prefix, first):
    """every snapshot >= first and every other output file of `new` equal to `ref`'s"""
    files_ref = sorted(f for f in os.listdir(ref) if not f.startswith("."))
    files_new = sorted(os.listdir(new))
    tab.true(f"{label}: same output files, no temporary left", files_ref == files_new,
             " ".join(sorted(set(files_ref) ^ set(files_new))) or f"{len(files_new)} files")
    snaps = list_snapshots(ref, prefix)
    worst, nds = [], 0
    for k in range(first, len(snaps)):
        bad, n = snapshot_differences(snaps[k], os.path.join(new, os.path.basename(snaps[k])))
        nds += n
        worst += [f"{k}:{b}" for b in bad]
    tab.true(f"{label}: snapshots {first}..{len(snaps) - 1}: {nds} datasets bitwise equal", not worst, " ".join(worst[:6]) or "all equal")
    for f in (f"{prefix}_diagnostics.csv", f"{prefix}.xdmf"):
        tab.true(f"{label}: {f} byte-identical", file_bytes(os.path.join(ref, f)) == file_bytes(os.path.join(new, f)))
    frag = [f for f in files_ref if "fragment" in f]
    if frag:
        tab.true(f"{label}: {len(frag)} fragment tables byte-identical",
                 all(os.path.exists(os.path.join(new, f)) and file_bytes(os.path.join(ref, f)) == file_bytes(os.path.join(new, f)) for f in frag))


def main():
    tab = Table("verify_restart: continuation from a snapshot is bitwise the uninterrupted run (2 -> 3, 2 -> 1 ranks)")
    cases = [("gas, periodic, rk2a", gas_scene, "gas", []),
             ("gas, periodic, 5dp (FSAL)", gas_scene, "gas", ["-ts_rk_type", "5dp"]),
             ("solid: Taylor bar N = 8", taylor_scene, "taylor", []),
             ("damage: pulled rod", rod_scene, "rod", [])]
    for label, make, prefix, opts in cases:
        scene = make()
        tag = prefix + ("_5dp" if opts else "")
        _, out, _, ref = run_spall(scene, 2, opts, tag=f"restart_ref_{tag}", timeout=600)
        done = parse_done_line(out)
        snaps = list_snapshots(ref, prefix)
        k = len(snaps) // 2
        s = read_snapshot(snaps[k])
        tab.section(f"{label}: {len(s['id'])} particles, {len(snaps)} snapshots, restart from snapshot {k} (step {s['step']}, t = {s['time']:.6g}) of a 2-rank run")
        if prefix == "rod":
            last = read_snapshot(snaps[-1])
            tab.gt("the rod fractured: particles with D = 1 at the end", int(np.sum(last["damage"] >= 1.0)), 0)
            tab.gt("flaws activated after the restart snapshot", int(np.sum(last["flaw_active"])) - int(np.sum(s["flaw_active"])), 0)
        if prefix == "taylor":
            last = read_snapshot(snaps[-1])
            tab.gt("plastic strain grows after the restart snapshot", float(last["plastic_strain"].max() - s["plastic_strain"].max()), 0.0)
        if prefix == "gas":
            nxt = read_snapshot(snaps[k + 1])  # wrapped into [0, 1) by the rebuild of its synchronisation
            tab.gt("particles that crossed the periodic boundary between the restart snapshot and the next",
                   int(np.sum(nxt["position"][:, 0] < s["position"][:, 0])), 0)
        for np_ in (3, 1):
            new = fresh_dir(f"restart_{tag}_{np_}")
            shutil.copytree(ref, new)
            _, o2, _, _ = run_spall(scene, np_, opts + ["-restart", os.path.join(new, os.path.basename(snaps[k]))], outdir=new, tag=f"restart_{tag}_{np_}", timeout=600)
            d2 = parse_done_line(o2)
            same_output(tab, f"{np_} rank(s)", ref, new, prefix, k + 1)
            tab.eq(f"{np_} rank(s): rebuilds reported at the end", d2.get("rebuilds"), done.get("rebuilds"))

        if prefix == "gas" and not opts:
            # -restart alone: options from the snapshot, output into another directory
            other = fresh_dir("restart_gas_elsewhere")
            _, o3, _, _ = run_spall(None, 1, ["-restart", snaps[k]], outdir=other, tag="restart_gas_elsewhere")
            bad, n = snapshot_differences(snaps[-1], os.path.join(other, os.path.basename(snaps[-1])))
            tab.section("gas: -restart <file> alone (scene from the snapshot), into another -output_dir, 1 rank")
            tab.true(f"final snapshot: {n} datasets bitwise equal", not bad, " ".join(bad))
            tab.true("diagnostics CSV byte-identical (rows up to the snapshot copied)",
                     file_bytes(os.path.join(ref, "gas_diagnostics.csv")) == file_bytes(os.path.join(other, "gas_diagnostics.csv")))
            tab.true("only the snapshots after the restart one are written there",
                     [os.path.basename(p) for p in list_snapshots(other, prefix)] == [os.path.basename(p) for p in snaps[k + 1:]])
            root = ET.parse(os.path.join(other, "gas.xdmf")).getroot()
            grids = root.findall("./Domain/Grid/Grid")
            files = [g.find("./Geometry/DataItem").text.split(":")[0] for g in grids]
            exist = [os.path.exists(f if os.path.isabs(f) else os.path.join(other, f)) for f in files]
            tab.eq("XDMF: one grid per snapshot of the whole series", len(grids), len(snaps))
            tab.true("XDMF: every referenced snapshot exists (earlier ones in the original directory)", all(exist), " ".join(files[:2]))
            # the end: nothing to do with the same end time, a continuation with a later one
            before = {f: file_bytes(os.path.join(other, f)) for f in os.listdir(other)}
            rc, o4, _, _ = run_spall(None, 1, ["-restart", os.path.join(other, os.path.basename(snaps[-1]))], outdir=other, tag="restart_gas_end")
            tab.eq("restart from the final snapshot: exit status", rc, 0)
            tab.true("... says there is nothing to do", "nothing to do" in o4)
            tab.true("... and leaves every file as it was", before == {f: file_bytes(os.path.join(other, f)) for f in os.listdir(other)})
            _, o5, _, _ = run_spall(None, 1, ["-restart", os.path.join(other, os.path.basename(snaps[-1])), "-ts_max_time", 0.35], outdir=other, tag="restart_gas_longer")
            d5 = parse_done_line(o5)
            tab.eq("... with -ts_max_time 0.35 it continues to t", d5.get("t"), 0.35)
            tab.eq("... and writes one more snapshot", len(list_snapshots(other, prefix)), len(snaps) - k)
    eos_warnings(tab)
    tab.finish()


def eos_counts(out):
    warns = [l for l in out.splitlines() if l.startswith("WARNING: EOS of material alu")]
    counts = [int(l.split(":")[1].split()[0]) for l in out.splitlines() if l.strip().startswith("EOS of material alu:")]
    return len(warns), (counts[0] if counts else None)


def eos_warnings(tab):
    """An EOS warning printed before the snapshot is not printed again after a restart, and the end summary's
    count of out-of-range evaluations is the uninterrupted run's (both are in the /restart group)."""
    opts = PLATE_MG + ["-ts_max_time", 1e-6, "-output_interval", 2.5e-7]
    _, out, _, ref = run_spall(None, 1, opts, tag="restart_eos_ref")
    w0, c0 = eos_counts(out)
    snaps = list_snapshots(ref, "plate")
    new = fresh_dir("restart_eos_2")
    shutil.copytree(ref, new)
    _, o2, _, _ = run_spall(None, 2, opts + ["-restart", os.path.join(new, os.path.basename(snaps[2]))], outdir=new, tag="restart_eos_2")
    w2, c2 = eos_counts(o2)
    tab.section("EOS warning across a restart: 1D aluminium plates at +-16 km/s (Mie-Grueneisen beyond its compression limit at step 55), restart from snapshot 2 of 4 on 2 ranks")
    tab.eq("uninterrupted run (1 rank): warnings for material alu", w0, 1)
    tab.eq("restarted run: warnings for material alu (printed before the snapshot)", w2, 0)
    tab.eq("restarted run: out-of-range evaluations in the end summary", c2, c0)
    same_output(tab, "2 ranks", ref, new, "plate", 3)


if __name__ == "__main__":
    main()
