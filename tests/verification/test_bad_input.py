#!/usr/bin/python3
"""Bad input: clean failure, a message naming the culprit, no output left behind, nothing made.

Each case runs share/scenes/sod.opts (unless noted) with one bad option and a
unique -output_dir under SPALL_WORK, in a fresh empty working directory,
with a 60 s timeout (a hang fails the case).
Checks per case:
* the exit status is 1 (Spall's own errors; PETSc's own code for the
  unreadable options file, which PETSc reports before Spall runs);
* stderr has a line starting with "spall: error:" (not for the unreadable
  options file);
* the message names the offending option and its value: the option by its
  exact name (e.g. "-body_right_upper"; for the unreadable options file, the
  file name), numbers matched numerically (PETSc prints -1 as "-1.").  A
  message that describes the culprit in other words ("Body right extends
  outside the domain", "Unknown material unobtainium") does not say which
  option to change and fails this check;
* the -output_dir does not exist afterwards and the working directory is
  still empty (no default output/ directory either);
* no particle was made: the runs carry -info :sys, and Spall's info line
  "making the N particles" (written when the bodies are turned into
  particles, or a snapshot read back) must not appear, so every case is
  detected before any allocation for particles.
Cases (issue 10 section 5 and the earlier battery): malformed numbers,
integers and logicals (PETSc's conversion error completed with the option),
NaN/Inf in scalars and in vector components (a generic check of the options
database), physically impossible states (negative gas pressure or energy,
negative end time, steps or interval, non-positive spacing), overlapping
bodies of one group, a body with no particles, an estimated memory beyond the
machine's, unwritable output directories (for root too: a virtual file system,
a path below a file), a full one (a file-size limit, `ulimit -f 64` with
SIGXFSZ ignored, smaller than a snapshot), truncated, foreign, non-HDF5 and
other-version restart files, a restart with another physics option or dimension, -restart
latest without snapshots, unknown types.  Collective errors are repeated on 2
ranks (no hang, no MPI_Abort noise instead of the message).
Mixed units are a warning, not an error: a body density 1000 times off its
material's reference density (g/cm^3 for kg/m^3) runs, exit 0, and the
warning names the option and the value.
"""

import concurrent.futures
import os
import re
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402

from vcommon import Table  # noqa: E402
from spall.run import run_spall, fresh_dir, spall_env, scene_path  # noqa: E402
from spall.io import list_snapshots  # noqa: E402

os.environ.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")  # idle ranks yield the core: the machine may be shared

HERE = os.path.dirname(os.path.abspath(__file__))
AXI_SCENE = os.path.join(HERE, "..", "..", "examples", "taylor_bar", "taylor_axi.opts")
GAS_E = """-dim 1
-domain_lower 0
-domain_upper 1
-bodies gas
-body_gas_shape box
-body_gas_lower 0
-body_gas_upper 1
-body_gas_material air
-body_gas_spacing 0.01
-body_gas_internal_energy 1
-ts_max_time 0.1
"""
SHELL = """-dim 2
-domain_lower -1,-1
-domain_upper 1,1
-bodies ring
-body_ring_shape shell
-body_ring_center 0,0
-body_ring_inner_radius 0.1
-body_ring_outer_radius 0.11
-body_ring_material air
-body_ring_spacing 0.5
-body_ring_pressure 1
-ts_max_time 0.1
"""
PLATE = """-dim 2
-domain_lower 0,0
-domain_upper 0.01,0.004
-bodies plate
-body_plate_shape box
-body_plate_lower 0.002,0.001
-body_plate_upper 0.008,0.003
-body_plate_material al6061
-body_plate_spacing 0.0005
-ts_max_steps 1
-output_prefix plate
-progress_interval 0
"""
MARKER = "making the"  # PetscInfo of SpallBodiesGenerate / SpallRestartLoad


def prepare():
    """restart files: a valid Sod snapshot, a truncated copy, a foreign HDF5 file, a text file, a 2D snapshot"""
    d = fresh_dir("bad_restart_files", create=True)
    _, _, _, sod = run_spall("sod", 1, ["-ts_max_steps", 4, "-output_step_interval", 2, "-progress_interval", 0], tag="bad_restart_sod")
    good = list_snapshots(sod, "sod")[1]
    trunc = os.path.join(d, "truncated.h5")
    with open(good, "rb") as fh:
        data = fh.read()
    with open(trunc, "wb") as fh:
        fh.write(data[: len(data) // 2])
    foreign = os.path.join(d, "foreign.h5")
    with h5py.File(foreign, "w") as fh:
        fh["particles/position"] = [[0.0], [1.0]]
        fh.attrs["time"] = 0.0
    other = os.path.join(d, "other_version.h5")
    with open(other, "wb") as fh:
        fh.write(data)
    with h5py.File(other, "r+") as fh:  # the same snapshot, as if written by another Spall version
        for obj in (fh, fh["restart"]):
            del obj.attrs["spall_version"]
            obj.attrs.create("spall_version", "0.0.9", dtype=h5py.string_dtype("ascii", 6))
    text = os.path.join(d, "notes.h5")
    with open(text, "w") as fh:
        fh.write("not an HDF5 file\n")
    _, _, _, sed = run_spall("sedov_2d", 1, ["-body_gas_spacing", 0.05, "-deposit_radius", 0.1, "-ts_max_steps", 2, "-progress_interval", 0], tag="bad_restart_sedov")
    twod = list_snapshots(sed, "sedov")[-1]
    empty = fresh_dir("bad_restart_empty", create=True)
    scenes = {}
    for name, text_ in (("gas_e", GAS_E), ("shell", SHELL), ("plate", PLATE)):
        scenes[name] = os.path.join(d, name + ".opts")
        with open(scenes[name], "w") as fh:
            fh.write(text_)
    return {"good": good, "trunc": trunc, "foreign": foreign, "other": other, "text": text, "twod": twod, "empty": empty, **scenes}


def cases(F):
    # (label, scene, options, names: alternatives for the option, value or None, np[, ulimit -f KiB])
    return [
        ("body density <= 0", "sod", ["-body_left_density", -1], ["-body_left_density"], -1.0, 1),
        ("gamma <= 1", "sod", ["-material_air_eos_gamma", 1.0], ["-material_air_eos_gamma"], 1.0, 1),
        ("spacing <= 0", "sod", ["-body_left_spacing", 0], ["-body_left_spacing"], 0.0, 1),
        ("negative spacing", "sod", ["-body_left_spacing", -0.01], ["-body_left_spacing"], -0.01, 1),
        ("body outside the domain", "sod", ["-body_right_upper", 1.5], ["-body_right_upper"], 1.5, 1),
        ("empty scene (no -bodies)", None,
         ["-dim", 1, "-domain_lower", 0, "-domain_upper", 1, "-ts_max_time", 0.1], ["-bodies"], None, 1),
        ("unknown kernel", "sod", ["-sph_kernel", "foo"], ["-sph_kernel"], "foo", 1),
        ("unknown partition weight", "sod", ["-partition_weight", "foo"], ["-partition_weight"], "foo", 1),
        ("unknown EOS", "sod", ["-material_air_eos_type", "foo"], ["-material_air_eos_type"], "foo", 1),
        ("unknown TS type", "sod", ["-ts_type", "foo"], ["-ts_type"], "foo", 1),
        ("misspelled option", "sod", ["-body_left_spacng", 0.01], ["-body_left_spacng"], 0.01, 1),
        ("unreadable options file", "/nonexistent.opts", [], ["/nonexistent.opts"], None, 1),
        ("unknown material name", "sod", ["-body_left_material", "unobtainium"], ["-body_left_material"], "unobtainium", 1),
        ("body density <= 0, 2 ranks", "sod", ["-body_left_density", -1], ["-body_left_density"], -1.0, 2),
        ("axisymmetric geometry in 1D", "sod", ["-geometry", "axisymmetric"], ["-geometry"], "axisymmetric", 1),
        ("axisymmetric axis not at x = 0", AXI_SCENE, ["-domain_lower", "-0.001,0"], ["-domain_lower"], -0.001, 1),
        ("axisymmetric with the hcp lattice", AXI_SCENE, ["-body_bar_lattice", "hcp"], ["-body_bar_lattice"], "hcp", 1),
        ("axisymmetric with density summation", AXI_SCENE, ["-sph_density", "summation", "-sph_h_evolution", "benz"], ["-sph_density"], "summation", 1),
        ("corrected stress divergence without the correction", "sod", ["-sph_kernel_correction_momentum", 1],
         ["-sph_kernel_correction_momentum"], "-sph_kernel_correction ", 1),
        # malformed values: PETSc's conversion error, completed with the option
        ("malformed number", "sod", ["-body_left_density", "1.0.0"], ["-body_left_density"], "1.0.0", 1),
        ("malformed number with a suffix, 2 ranks", "sod", ["-sph_hfact", "1.5x"], ["-sph_hfact"], "1.5x", 2),
        ("malformed integer", "sod", ["-ts_max_steps", "10.5"], ["-ts_max_steps"], "10.5", 1),
        ("malformed logical", "sod", ["-sph_kernel_correction", "maybe"], ["-sph_kernel_correction"], "maybe", 1),
        # NaN / Inf anywhere
        ("NaN scalar", "sod", ["-sph_hfact", "nan"], ["-sph_hfact"], "nan", 1),
        ("Inf scalar", "sod", ["-ts_max_time", "inf"], ["-ts_max_time"], "inf", 1),
        ("number that overflows to Inf", "sod", ["-body_left_pressure", "1e999"], ["-body_left_pressure"], "1e999", 1),
        ("NaN vector component (2D)", "sedov_2d", ["-domain_upper", "1,nan"], ["-domain_upper"], "1,nan", 1),
        ("Inf vector component, 2 ranks", "sedov_2d", ["-body_gas_velocity", "0,inf"], ["-body_gas_velocity"], "0,inf", 2),
        # physically impossible states
        ("negative gas pressure", "sod", ["-body_left_pressure", -1], ["-body_left_pressure"], -1.0, 1),
        ("negative gas internal energy", F["gas_e"], ["-body_gas_internal_energy", -1], ["-body_gas_internal_energy"], -1.0, 1),
        ("negative end time", "sod", ["-ts_max_time", -1], ["-ts_max_time"], -1.0, 1),
        ("negative number of steps", "sod", ["-ts_max_steps", -5], ["-ts_max_steps"], -5.0, 1),
        ("negative output interval", "sod", ["-output_interval", -0.1], ["-output_interval"], -0.1, 1),
        ("negative checkpoint interval", "sod", ["-checkpoint_wall_interval", -1], ["-checkpoint_wall_interval"], -1.0, 1),
        ("overlapping bodies of one group", "sod", ["-body_right_lower", 0.4, "-body_right_group", "left"], ["-body_right_group"], "left", 1),
        ("a body with no particles", F["shell"], [], ["-body_ring_spacing"], 0.5, 1),
        ("memory beyond the machine's", "sod", ["-body_left_spacing", 1e-12], ["-body_left_spacing"], 1e-12, 1),
        ("memory beyond the machine's, 2 ranks", "sedov_2d", ["-body_gas_spacing", 1e-6], ["-body_gas_spacing"], 1e-6, 2),
        # output directory
        ("unwritable output directory (virtual file system)", "sod", ["-output_dir", "/proc/spall_out"], ["-output_dir"], "/proc/spall_out", 1),
        ("output directory below a regular file", "sod", ["-output_dir", "/dev/null/out"], ["-output_dir"], "/dev/null/out", 1),
        ("full output directory (ulimit -f 64 KiB)", "sod", [], ["-output_dir"], "ulimit -f", 1, 64),
        # restart files
        ("restart file that does not exist", "sod", ["-restart", "/nonexistent/sod_000001.h5"], ["-restart"], "/nonexistent/sod_000001.h5", 1),
        ("truncated restart file", "sod", ["-restart", F["trunc"]], ["-restart"], "truncated", 1),
        ("foreign HDF5 restart file", "sod", ["-restart", F["foreign"]], ["-restart"], "not a Spall snapshot", 1),
        ("restart file that is not HDF5", "sod", ["-restart", F["text"]], ["-restart"], "not an HDF5 file", 1),
        ("restart file of another Spall version", "sod", ["-restart", F["other"]], ["-restart"], "0.0.9", 1),
        ("restart with another physics option", "sod", ["-restart", F["good"], "-sph_av_alpha", 0.5], ["-sph_av_alpha"], 0.5, 1),
        ("restart with another physics option, 2 ranks", "sod", ["-restart", F["good"], "-sph_kernel", "wendland_c2"], ["-sph_kernel"], "wendland_c2", 2),
        ("restart of a 2D snapshot in a 1D scene", "sod", ["-restart", F["twod"]], ["-dim"], 1.0, 1),
        ("-restart latest without a snapshot", "sod", ["-restart", "latest", "-output_dir", F["empty"]], ["-output_dir", "-restart latest"], F["empty"], 1),
    ]


NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def value_named(msg, value):
    if value is None:
        return True
    if isinstance(value, str):
        return value in msg
    return any(abs(float(tok) - value) <= 1e-12 * max(1.0, abs(value)) for tok in NUM.findall(msg))


def run_limited(scene, opts, outdir, cwd, kib):
    """one rank under a file-size limit: the limit applies to Spall only (Open MPI's own session files stay
    outside it), SIGXFSZ ignored so that a write past it fails with EFBIG instead of killing the process"""
    env = spall_env()
    inner = " ".join([f"trap '' XFSZ; ulimit -f {kib}; exec", env["exe"], "-options_file", scene_path(scene)] + [str(o) for o in opts] + ["-output_dir", outdir])
    cmd = [env["mpiexec"]] + env["mpi_flags"] + ["--mca", "btl", "self,tcp", "-n", "1", "bash", "-c", inner]
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    print(f"[run_limited] ulimit -f {kib}: rc={p.returncode}  {inner}", flush=True)
    return p.returncode, p.stdout, p.stderr


def run_case(case, outdir, cwd):
    label, scene, opts, names, value, np_ = case[:6]
    kib = case[6] if len(case) > 6 else None
    if kib:
        return run_limited(scene, opts + ["-info", ":sys"], outdir, cwd, kib)
    rc, out, err, _ = run_spall(scene, np_, opts + ["-info", ":sys"], workdir=cwd, expect_fail=True,
                                outdir=False if "-output_dir" in opts else outdir, timeout=60)
    return rc, out, err


def main():
    tab = Table("verify_bad_input: clean errors, named culprits, no output, nothing made")
    F = prepare()
    all_cases = cases(F)
    # every case in its own directories, run 4 at a time (they are short and mostly wait for mpiexec)
    dirs = []
    for case in all_cases:
        label, opts = case[0], case[2]
        outdir = [o for i, o in enumerate(opts) if i and opts[i - 1] == "-output_dir"]
        outdir = outdir[0] if outdir else fresh_dir("bad_" + label)
        dirs.append((outdir, fresh_dir("badcwd_" + label, create=True), os.path.exists(outdir)))
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda a: run_case(*a), [(c, d[0], d[1]) for c, d in zip(all_cases, dirs)]))
    for case, (outdir, cwd, existed), (rc, out, err) in zip(all_cases, dirs, results):
        label, scene, opts, names, value, np_ = case[:6]
        tab.section(f"{label}: {' '.join(str(o) for o in opts) or scene}" + (f" ({np_} ranks)" if np_ > 1 else ""))
        errlines = [l for l in err.splitlines() if l.strip()]
        spall_line = next((l for l in errlines if l.startswith("spall: error:")), None)
        if scene == "/nonexistent.opts":
            tab.true("exit status non-zero", rc != 0, f"rc = {rc}")
            tab.info("exit status (PETSc's own error code)", rc)
            msg = err
        else:
            tab.eq("exit status", rc, 1)
            tab.true("stderr has a line starting with 'spall: error:'", spall_line is not None,
                     spall_line or (errlines[0] if errlines else "(empty stderr)"))
            msg = "\n".join(l for l in errlines if not l.startswith("[")) if spall_line else err
            msg = msg[msg.find("spall: error:"):] if spall_line else msg
        matched = [n for n in names if n in msg]
        tab.true("message names the option", bool(matched),
                 ("matched " + repr(matched[0]) + ("" if matched[0] == names[0] else f" (not {names[0]!r} verbatim)"))
                 if matched else f"none of {names}")
        if value is not None:
            tab.true("message names the value", value_named(msg, value), repr(value))
        if existed:
            tab.true("output directory left as it was (empty)", os.path.isdir(outdir) and not os.listdir(outdir), outdir)
        else:
            tab.true("no output directory left", not os.path.exists(outdir), outdir)
        left = os.listdir(cwd)
        tab.true("working directory still empty", not left, ",".join(left) or "empty")
        tab.true("no particle made (no 'making the ... particles' info line)", MARKER not in out,
                 next((l for l in out.splitlines() if MARKER in l), ""))
        tab.true("no 'done step' line on stdout", "done step" not in out)
        print(f"   stderr: {msg.strip().splitlines()[0] if msg.strip() else '(empty)'}")
        shutil.rmtree(cwd, ignore_errors=True)
    tab.section(f"{len(all_cases)} cases above (>= 30); a warning, not an error: mixed units")
    tab.le("bad-input cases >= 30", -len(all_cases), -30)
    rc, out, err, odir = run_spall(F["plate"], 1, ["-body_plate_density", 2.703], tag="bad_units")
    warn = next((l for l in out.splitlines() if l.startswith("WARNING") and "-body_plate_density" in l), "")
    tab.eq("aluminium plate at density 2.703 (g/cm^3; rho0 2703 kg/m^3): exit status", rc, 0)
    tab.true("... warning naming the option and the value", "2.703" in warn and "mixed units" in warn, warn)
    tab.true("... the run completes (1 step)", len(list_snapshots(odir, "plate")) >= 2)
    tab.finish()


if __name__ == "__main__":
    main()
