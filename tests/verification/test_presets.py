#!/usr/bin/python3
"""The fidelity-preset mechanism (-sph_fidelity draft|standard|high, src/sys/presets.c, share/presets/).

What it must do: pick share/presets/<regime>_<dim>d_<fidelity>.opts, else <regime>_<fidelity>.opts, by the
regime of the scene's materials (gas: no strength; solid: strength; fracture: damage) and the scene's -dim
(Spall's default 3 if unset), insert its options below the scene and the command line
(a key they set is kept), list what each preset sets under -help, report what it set and what it left, and
refuse an unknown preset or a missing file with exit status 1, a message naming the option and value, and
no output.  (Whether the presets sit on the error-cost front is measured by the studies, docs/accuracy.md.)

Checks, each against the preset files themselves, read here independently (keys and values):
* regime: a 1D gas scene -> gas_1d_*.opts, an elastic scene -> solid_*.opts (no solid_1d_*.opts: the
  generic file), elastic + damage -> fracture_*.opts (the modules report's "preset:" line names the regime
  and the file);
* dimension: a 2D and a 3D (no -dim: Spall's default) gas scene get gas_standard.opts and the kernel it
  names (wendland_c2, SimView's "Kernel" line), the 1D scene gas_1d_standard.opts and the cubic spline; a
  command-line -sph_kernel cubic_spline in the 2D scene wins and is reported as left to the command line;
* applied: on a scene without numerical options, every key of gas_1d_standard.opts is reported as set, and
  its values reach the solver (the SimView line "density summation, h benz (hfact 1.5) ... conduction 1");
* precedence: a command-line -sph_hfact 1.2 is kept over the preset's 1.5 (SimView shows 1.2), and with
  share/scenes/sod.opts (which sets its own numerics) -sph_fidelity draft sets only the keys sod.opts lacks;
* -spacing_scale of the draft preset coarsens the bodies (200 -> 100 particles on Sod's left body);
* -help lists the three presets of the scene's regime and dimension with their keys and file names;
* bad input: -sph_fidelity ultra, -sph_fidelity high with an empty -presets_path directory, and
  -spacing_scale 0: exit 1, the message names the option and the value, no output directory is created.
"""

import os
import re
import shlex
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from vcommon import Table  # noqa: E402
from spall.run import run_spall, spall_env, fresh_dir  # noqa: E402

GAS = ("-dim 1 -domain_lower 0 -domain_upper 1 -domain_bc_x wall -bodies left,right -body_left_shape box "
       "-body_left_lower 0 -body_left_upper 0.5 -body_left_material air -body_left_spacing 0.01 "
       "-body_left_pressure 1 -body_right_shape box -body_right_lower 0.5 -body_right_upper 1 "
       "-body_right_material air -body_right_spacing 0.01 -body_right_pressure 0.1 -ts_max_steps 2 -ts_max_time 1 "
       "-progress_interval 0 -output_interval 0").split()
BAR = ("-dim 1 -domain_lower -1.2 -domain_upper 1.2 -domain_bc_x open -bodies bar -material_bar_eos_type linear "
       "-material_bar_eos_rho0 1 -material_bar_eos_c0 1 -material_bar_density 1 -body_bar_shape box "
       "-body_bar_lower -1 -body_bar_upper 1 -body_bar_material bar -body_bar_spacing 0.02 -body_bar_velocity 0.01 "
       "-ts_max_steps 2 -ts_max_time 1 -progress_interval 0 -output_interval 0").split()
ELASTIC = "-material_bar_strength_type elastic -material_bar_shear_modulus 0.5".split()
GAS2 = ("-dim 2 -domain_lower 0,0 -domain_upper 1,1 -domain_bc_x wall -domain_bc_y wall -bodies gas "
        "-body_gas_shape box -body_gas_lower 0,0 -body_gas_upper 1,1 -body_gas_material air -body_gas_spacing 0.1 "
        "-body_gas_pressure 1 -ts_max_steps 2 -ts_max_time 1 -progress_interval 0 -output_interval 0").split()
#: the same box in 3D without -dim (Spall's default dimension, 3)
GAS3 = ("-domain_lower 0,0,0 -domain_upper 1,1,1 -domain_bc_x wall -domain_bc_y wall -domain_bc_z wall -bodies gas "
        "-body_gas_shape box -body_gas_lower 0,0,0 -body_gas_upper 1,1,1 -body_gas_material air -body_gas_spacing 0.25 "
        "-body_gas_pressure 1 -ts_max_steps 2 -ts_max_time 1 -progress_interval 0 -output_interval 0").split()
DAMAGE = "-material_bar_damage_type grady_kipp -material_bar_weibull_k 1e10 -material_bar_weibull_m 6".split()


def preset_file(regime, fid, dim=None):
    """(path, [(key, value)]) of a shipped preset (<regime>_<dim>d_<fid>.opts if dim is given), parsed here:
    tokens after '#' dropped, a key is '-x...' and takes the next token as value unless that is a key"""
    name = f"{regime}_{dim}d_{fid}.opts" if dim else f"{regime}_{fid}.opts"
    path = os.path.join(spall_env()["share"], "presets", name)
    toks = []
    with open(path) as fh:
        for line in fh:
            toks += shlex.split(line.split("#", 1)[0])
    pairs, i = [], 0
    while i < len(toks):
        k = toks[i]
        v = toks[i + 1] if i + 1 < len(toks) and not re.match(r"^-[A-Za-z]", toks[i + 1]) else None
        pairs.append((k, v))
        i += 2 if v is not None else 1
    return path, pairs


def preset_line(out):
    m = re.search(r"^\s+preset: (.*)$", out, re.M)
    return m.group(1) if m else ""


def main():
    tab = Table("verify_presets: -sph_fidelity presets (regime, precedence, -help, bad input)")
    tab.section("regime from the materials")
    for label, opts, regime, dim in (("1D gas (no strength)", GAS, "gas", 1), ("elastic bar", BAR + ELASTIC, "solid", None),
                                     ("elastic bar with damage", BAR + ELASTIC + DAMAGE, "fracture", None)):
        _, out, _, _ = run_spall(None, 1, opts + ["-sph_fidelity", "standard"], tag=f"preset_{regime}")
        line = preset_line(out)
        path, _ = preset_file(regime, "standard", dim)
        tab.true(f"{label}: regime {regime}, file {os.path.basename(path)}",
                 line.startswith(f"-sph_fidelity standard for the {regime} regime ({path})"), line[:90])

    tab.section("dimension: gas_1d_*.opts in 1D, gas_*.opts in 2D and 3D")
    for label, opts, dim, tag in (("1D gas", GAS, 1, "preset_dim1"), ("2D gas", GAS2, None, "preset_dim2"),
                                  ("3D gas (no -dim)", GAS3, None, "preset_dim3")):
        path, pairs = preset_file("gas", "standard", dim)
        want = dict(pairs).get("-sph_kernel", "cubic_spline")  # Spall's default kernel if the file sets none
        _, out, _, _ = run_spall(None, 1, opts + ["-sph_fidelity", "standard"], tag=tag)
        line = preset_line(out)
        kern = re.search(r"^\s+Kernel (\w+) \(dimension (\d)", out, re.M)
        tab.true(f"{label}: file {os.path.basename(path)}", line.startswith(f"-sph_fidelity standard for the gas regime ({path})"), line[:90])
        tab.true(f"{label}: kernel {want} (the file's)", kern is not None and kern.group(1) == want,
                 f"Kernel {kern.group(1)} dimension {kern.group(2)}" if kern else "no Kernel line")
    _, out, _, _ = run_spall(None, 1, GAS2 + ["-sph_fidelity", "standard", "-sph_kernel", "cubic_spline"], tag="preset_dim2_cmd")
    kern = re.search(r"^\s+Kernel (\w+)", out, re.M)
    tab.true("2D gas, command-line -sph_kernel cubic_spline wins", kern is not None and kern.group(1) == "cubic_spline",
             kern.group(0).strip() if kern else "no Kernel line")
    tab.true("... and is reported as left to the command line", "left to the scene and command line: -sph_kernel" in preset_line(out),
             preset_line(out)[-60:])

    tab.section("applied below the scene and the command line")
    path, pairs = preset_file("gas", "standard", 1)
    _, out, _, _ = run_spall(None, 1, GAS + ["-sph_fidelity", "standard"], tag="preset_applied")
    line = preset_line(out)
    m = re.search(r": set (.*); left to the scene and command line: (.*)$", line)
    applied = m.group(1) if m else ""
    want = " ".join(k + (f" {v}" if v is not None else "") for k, v in pairs)
    tab.true("every key of gas_1d_standard.opts reported as set, with its value", applied == want, applied)
    tab.true("nothing left to the scene", m is not None and m.group(2) == "nothing", m.group(2) if m else "")
    view = re.search(r"^\s+density (\w+), h (\w+) \(hfact ([0-9.]+)\), AV .*conduction ([0-9.]+)", out, re.M)
    vals = dict(pairs)
    tab.true("the solver runs with them (SimView: density, h, hfact, conduction)",
             view is not None and view.group(1) == vals["-sph_density"] and view.group(2) == vals["-sph_h_evolution"]
             and float(view.group(3)) == float(vals["-sph_hfact"]) and float(view.group(4)) == float(vals["-sph_ac_alpha"]),
             view.group(0).strip() if view else "no SimView line")
    _, out, _, _ = run_spall(None, 1, GAS + ["-sph_fidelity", "standard", "-sph_hfact", 1.2], tag="preset_cmdline")
    view = re.search(r"\(hfact ([0-9.]+)\)", out)
    tab.eq("command-line -sph_hfact 1.2 wins over the preset's", float(view.group(1)) if view else -1.0, 1.2)
    tab.true("... and is reported as left to the command line", "left to the scene and command line: -sph_hfact" in preset_line(out))
    # sod.opts sets density, h evolution, hfact and conduction itself: the draft preset adds only what it lacks
    _, dpairs = preset_file("gas", "draft", 1)
    sod_keys = {"-sph_density", "-sph_h_evolution", "-sph_hfact", "-sph_ac_alpha"}
    _, out, _, _ = run_spall("sod", 1, ["-sph_fidelity", "draft", "-ts_max_steps", 2, "-output_interval", 0,
                                        "-progress_interval", 0], tag="preset_sod")
    line = preset_line(out)
    m = re.search(r": set (.*); left to the scene and command line: (.*)$", line)
    want_set = " ".join(k + (f" {v}" if v is not None else "") for k, v in dpairs if k not in sod_keys)
    want_kept = " ".join(k for k, _ in dpairs if k in sod_keys)
    tab.true("sod.opts + draft: set only the keys the scene lacks", m is not None and m.group(1) == want_set, m.group(1) if m else line)
    tab.true("sod.opts + draft: the scene's numerical keys kept", m is not None and m.group(2) == want_kept, m.group(2) if m else "")
    scale = float(dict(dpairs).get("-spacing_scale", 1))
    left = re.search(r"body left: (\d+) particles, cubic lattice spacing ([0-9.e-]+)", out)
    tab.rel("-spacing_scale of the draft preset: left body spacing", float(left.group(2)) if left else -1, 0.0025 * scale, 1e-12)
    tab.eq("left body particles (200 at the scene's spacing)", int(left.group(1)) if left else -1, round(200 / scale))

    tab.section("-help")
    _, out, _, _ = run_spall(None, 1, GAS + ["-help"], tag="preset_help", outdir=False)
    m = re.search(r"-sph_fidelity <now none : formerly none> (.*)$", out, re.M)
    text = m.group(1) if m else ""
    for fid in ("draft", "standard", "high"):
        path, pairs = preset_file("gas", fid, 1)
        want = ", ".join(k + (f" {v}" if v is not None else "") for k, v in pairs)
        tab.true(f"-help lists gas {fid} = its keys ({os.path.basename(path)})", f"{fid} = {want} ({os.path.basename(path)})" in text, "")

    tab.section("bad input")
    for label, opts, needle in (("unknown preset", ["-sph_fidelity", "ultra"], "ultra for -sph_fidelity"),
                                ("no preset file on -presets_path", ["-sph_fidelity", "high", "-presets_path", fresh_dir("preset_empty", create=True)],
                                 "-sph_fidelity high: no preset file gas_high.opts"),
                                ("non-positive -spacing_scale", ["-spacing_scale", 0], "Non-physical -spacing_scale 0")):
        outdir = fresh_dir("preset_bad")
        rc, out, err, _ = run_spall(None, 1, GAS + opts, expect_fail=True, outdir=outdir, tag="preset_bad")
        tab.eq(f"{label}: exit status", rc, 1)
        tab.true(f"{label}: message names the option and value", needle in err + out, (err.strip().splitlines() or [""])[0][:80])
        tab.true(f"{label}: no output directory", not os.path.exists(outdir))
    tab.finish()


if __name__ == "__main__":
    main()
