#!/usr/bin/python3
"""The Spall side of the Taylor-bar comparison: examples/taylor_bar's scene with a frictionless wall, one rank.

    /usr/bin/python3 benchmarks/peers/taylor_spall.py N [--full] [--outdir DIR] [--exe build/bin/spall]

Writes the scene with examples/taylor_bar/make_scene.py (quarter model: symmetry planes x = 0, y = 0; contact
wall at z = 0 with -contact_friction 0, i.e. mirror images and the default wall repulsion, no friction; the
README's numerics otherwise), runs it on one rank under `nice -n 10` and prints one JSON line: particles,
steps, wall seconds, Lf and Df of the last snapshot (examples/taylor_bar/measure.py).
--full: the whole bar (no symmetry planes, open lateral faces), 4x the particles, for the cost of the symmetry.
--lagged: -material_copper_strain_rate_measure plastic (the Johnson-Cook rate of the previous step, the default
before the consistent rate; examples/taylor_bar/README.md "One-factor study"), for the record.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "examples", "taylor_bar"))
import make_scene  # noqa: E402
import measure  # noqa: E402


LAGGED = "-material_copper_strain_rate_measure plastic"


def scene_text(N, v, outdir, t_end, full, lagged=False):
    text = make_scene.scene(N, v, t_end=t_end, out_interval=t_end / 4, mu=0.0, outdir=outdir,
                            extra=LAGGED if lagged else "")
    if full:
        out = []
        for ln in text.splitlines():
            if ln.startswith("-domain_lower"):
                ln = "-domain_lower -0.010,-0.010,0"
            elif ln.startswith("-domain_bc_x_lower") or ln.startswith("-domain_bc_y_lower"):
                continue   # open faces (the default)
            out.append(ln)
        text = "\n".join(out) + "\n"
    return text


def shape_full(snap, N):
    import numpy as np
    dx, dz = measure.steps(N)
    x = measure.bar(snap)
    z = x[:, 2]
    face = z < z.min() + dx
    return float(z.max() - z.min() + dz), float(np.mean([x[face, a].max() - x[face, a].min() + dx for a in (0, 1)]))


def run(N, v=190.0, outdir=None, t_end=8e-5, exe=None, full=False, nice=True, lagged=False):
    code = "spall" + ("_full" if full else "") + ("_lagged" if lagged else "")
    outdir = os.path.abspath(outdir or f"output/peers/spall/N{N}{code[5:]}")
    os.makedirs(outdir, exist_ok=True)
    opts = os.path.join(outdir, "scene.opts")
    with open(opts, "w") as fh:
        fh.write(scene_text(N, v, outdir, t_end, full, lagged))
    exe = exe or os.path.join(ROOT, "build", "bin", "spall")
    cmd = (["nice", "-n", "10"] if nice else []) + [exe, "-options_file", opts]
    t0 = time.perf_counter()
    r0 = os.times()
    with open(os.path.join(outdir, "run.log"), "w") as log:
        subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    r1 = os.times()
    cpu = (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system)
    a = measure.analyse(outdir, N)
    lf, df = shape_full(a["last"], N) if full else (a["Lf"], a["Df"])
    return dict(code=code, N=N, particles=a["n"], steps=a["steps"], wall=wall, cpu=cpu,
                t_end=float(a["t_end"]), Lf=lf, Df=df, ke_final=a["ke_final"], t_stop=a["t_stop"])


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("N", type=int)
    ap.add_argument("--v", type=float, default=190.0)
    ap.add_argument("--outdir")
    ap.add_argument("--exe")
    ap.add_argument("--t-end", type=float, default=8e-5)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--lagged", action="store_true", help="-material_copper_strain_rate_measure plastic")
    a = ap.parse_args(argv)
    print(json.dumps(run(a.N, a.v, a.outdir, a.t_end, a.exe, a.full, lagged=a.lagged)))


if __name__ == "__main__":
    main(sys.argv[1:])
