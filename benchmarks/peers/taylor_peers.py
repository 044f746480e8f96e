#!/usr/bin/python3
"""Time to solution at equal accuracy, Spall against LAMMPS (MACHDYN TLSPH): the copper Taylor bar at 190 m/s.

    sh benchmarks/peers/setup_lammps.sh                     # once: venv with the PyPI `lammps` wheel
    /usr/bin/python3 benchmarks/peers/taylor_peers.py run  [--spall 8,12,16,20] [--lammps 8,12,16] [--repeat 1]
    /usr/bin/python3 benchmarks/peers/taylor_peers.py report [--json output/peers/taylor_peers.json] [--png FILE]
                                                             [--reference fem|experiment|own] [--targets 0.04,0.02]

`run` runs the two codes one after the other, interleaved by resolution (Spall N, LAMMPS N, Spall N', ...; one
core each, `nice -n 10`, one run at a time), appends one JSON record per run to output/peers/taylor_peers.json
(taylor_spall.py and taylor_lammps.py describe the two scenes) and prints them.
`report` prints the table (Lf, Df, their error against the converged FE answer of the model, against the
experiment and against each code's own finest run, core-seconds) and the core-seconds each code needs to reach a
given Lf error, interpolated log-log on the measured error-cost curves, and writes the PNG (error vs core-seconds,
both codes, one panel per reference). `--reference fem|experiment|own` (default fem) is the yardstick of the time
to solution at equal error (`--targets`, default 5, 4, 3, 2, 1 %); the other two are printed after it.

The yardstick: both codes discretise the same model (Mie-Grueneisen, Johnson-Cook 1983 constants), so "equal
accuracy" is equal distance from that model's converged answer, not from the experiment (which the model misses
by +7 % in Lf on this frictionless wall): tests/verification/fem_taylor.py, an independent axisymmetric
Lagrangian FE code with the same material model, gives Lf 17.366 +- 0.059 mm, Df 14.910 +- 0.152 mm
(spall.metrics.TAYLOR_FEM[(190, "slip")]; examples/taylor_bar/README.md "Independent finite-element reference").

Core-seconds: the user+system CPU time of the whole process on one core (1 rank, 1 thread), start to end of
the run, the input writing and the measurement excluded (`--time wall`: its wall time instead; on a machine shared
with other jobs the CPU time is the steadier of the two).
"""
import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
from spall.metrics import TAYLOR_EXPERIMENT, TAYLOR_FEM  # noqa: E402

LF_EXP, DF_EXP = TAYLOR_EXPERIMENT[190]   # Johnson & Cook 1983 at 190 m/s (examples/taylor_bar/README.md)
# the converged answer of the same model on a frictionless wall, from the independent axisymmetric FE code
# tests/verification/fem_taylor.py (examples/taylor_bar/README.md "Independent finite-element reference"):
# Lf 17.366 +- 0.059 mm, Df 14.910 +- 0.152 mm
LF_FEM, DF_FEM = TAYLOR_FEM[(190, "slip")]
JSON = "output/peers/taylor_peers.json"


def do_run(a):
    import taylor_lammps
    import taylor_spall
    sp = [int(x) for x in a.spall.split(",") if x]
    lm = [int(x) for x in a.lammps.split(",") if x]
    full = [int(x) for x in a.spall_full.split(",") if x]
    lagged = [int(x) for x in a.spall_lagged.split(",") if x]
    jobs = []
    for _ in range(a.repeat):
        for k in range(max(len(sp), len(lm))):
            if k < len(sp):
                jobs.append(("spall", sp[k]))
            if k < len(lm):
                jobs.append(("lammps", lm[k]))
        jobs += [("spall_full", n) for n in full]
        jobs += [("spall_lagged", n) for n in lagged]
    os.makedirs(os.path.dirname(a.json), exist_ok=True)
    for code, N in jobs:
        load = os.getloadavg()[0]
        if code == "lammps":
            r = taylor_lammps.run(N, t_end=a.t_end)
        else:
            r = taylor_spall.run(N, t_end=a.t_end, full=(code == "spall_full"), lagged=(code == "spall_lagged"))
        r["load_before"] = load
        with open(a.json, "a") as fh:
            fh.write(json.dumps(r) + "\n")
        print(json.dumps({k: v for k, v in r.items() if k != "hist"}), flush=True)


def load(path):
    recs = [json.loads(ln) for ln in open(path) if ln.strip()]
    by = {}
    for r in recs:   # several runs of one (code, N): the median time, the (identical) shape
        by.setdefault((r["code"], r["N"]), []).append(r)
    out = {}
    for key, rs in by.items():
        r = dict(rs[-1])
        for q in ("wall", "cpu"):
            ws = sorted(x[q] for x in rs)
            r[q + "s"] = ws
            r[q] = ws[len(ws) // 2] if len(ws) % 2 else 0.5 * (ws[len(ws) // 2 - 1] + ws[len(ws) // 2])
        out[key] = r
    return out


def interp_cost(points, target):
    """(core-seconds, qualifier) at error `target` on the curve [(cost, err)]: the first crossing in cost order,
    log-log between the two measured points that bracket it; ("<=", cost) when the cheapest run already meets the
    target (the cost is at most that); None when no measured run reaches the target"""
    pts = sorted(points)
    if not pts:
        return None
    if pts[0][1] <= target:
        return pts[0][0], "<="
    for (c0, e0), (c1, e1) in zip(pts, pts[1:]):
        if e0 > target >= e1:
            if e1 <= 0:
                return c1, "<="
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(c0) + f * (math.log(c1) - math.log(c0))), "="
    return None


NAME = {"spall": "Spall (quarter)", "lammps": "LAMMPS MACHDYN (full + mirror)", "spall_full": "Spall (full)",
        "spall_lagged": "Spall (quarter, lagged rate)"}
REF_TITLE = {"fem": f"the FE answer of the model ({1e3 * LF_FEM:.3f} mm)",
             "experiment": f"the experiment ({1e3 * LF_EXP:.2f} mm)",
             "own": "its own finest run (excluding the finest run)"}
REF_KEY = {"fem": "fl", "experiment": "el", "own": "ol"}
TARGETS = {"fem": [0.05, 0.04, 0.03, 0.02, 0.01], "experiment": [0.06, 0.04, 0.03], "own": [0.02, 0.01, 0.005]}


def time_to_error(codes, curves, key, targets, sym):
    """the core-seconds each code needs to reach |Lf error| `key` <= each target, and Spall / LAMMPS; where LAMMPS
    does not reach it, Spall's cost over LAMMPS's most expensive run bounds the ratio from above"""
    for t in targets:
        row, cost = [], {}
        for c in codes:
            if len(curves[c]) < 2:   # a single run (the full or lagged Spall bar): no curve
                continue
            pts = [(p["cost"], p[key]) for p in curves[c] if not (key == "ol" and p is curves[c][-1])
                   and not math.isnan(p[key])]
            cost[c] = interp_cost(pts, t)
            if cost[c]:
                row.append(f"{NAME[c]} {'<= ' if cost[c][1] == '<=' else ''}{cost[c][0]:.1f} s")
            else:
                best = min(pts, key=lambda q: q[1]) if pts else None
                row.append(f"{NAME[c]} not reached" + (f" (best {100 * best[1]:.2f} % at {best[0]:.1f} s; "
                                                       f"most expensive run {max(pts)[0]:.1f} s)" if best else ""))
        ratio = ""
        if cost.get("spall") and cost.get("lammps"):
            q = "<= " if cost["spall"][1] == "<=" else ""
            ratio = f"; Spall/LAMMPS {q}{cost['spall'][0] / cost['lammps'][0]:.3f}"
            ratio += f" (whole bar in both: {q}{sym * cost['spall'][0] / (0.5 * cost['lammps'][0]):.3f})"
        elif cost.get("spall") and "lammps" in cost:
            top = max(p["cost"] for p in curves["lammps"] if not (key == "ol" and p is curves["lammps"][-1]))
            ratio = (f"; LAMMPS does not reach it in the measured range: Spall/LAMMPS < {cost['spall'][0] / top:.3f} "
                     f"(whole bar in both: < {sym * cost['spall'][0] / (0.5 * top):.3f})")
        print(f"  {100 * t:.2f} %: " + ", ".join(row) + ratio)


def do_report(a):
    recs = load(a.json)
    codes = [c for c in ("spall", "lammps", "spall_full", "spall_lagged") if any(k[0] == c for k in recs)]
    curves = {}
    print(f"Lf, Df against the FE answer of the model ({1e3 * LF_FEM:.3f} +- 0.059 mm, {1e3 * DF_FEM:.3f} +- 0.152 mm; "
          f"tests/verification/fem_taylor.py), the experiment ({1e3 * LF_EXP:.2f}, {1e3 * DF_EXP:.2f} mm) and each "
          f"code's own finest run")
    print("| code | N | particles | steps | core-s (CPU) | wall s | Lf mm | Lf vs FE | Lf vs exp | Lf vs own finest | "
          "Df mm | Df vs FE | Df vs exp | Df vs own finest | us/particle-step |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    linf = {}
    for c in codes:
        Ns = sorted(n for (cc, n) in recs if cc == c)
        if len(Ns) >= 3:   # first order in dx: Lf = Linf + a/N, least squares over the three finest runs
            xs = [1.0 / n for n in Ns[-3:]]
            ys = [recs[(c, n)]["Lf"] for n in Ns[-3:]]
            mx, my = sum(xs) / 3, sum(ys) / 3
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
            linf[c] = (my - slope * mx, Ns[-3:])
    for c in codes:
        Ns = sorted(n for (cc, n) in recs if cc == c)
        fin = recs[(c, Ns[-1])]
        curves[c] = []
        for n in Ns:
            r = recs[(c, n)]
            fl, fd = (r["Lf"] - LF_FEM) / LF_FEM, (r["Df"] - DF_FEM) / DF_FEM
            el, ed = (r["Lf"] - LF_EXP) / LF_EXP, (r["Df"] - DF_EXP) / DF_EXP
            ol, od = (r["Lf"] - fin["Lf"]) / fin["Lf"], (r["Df"] - fin["Df"]) / fin["Df"]
            ups = 1e6 * r[a.time] / (r["steps"] * r["particles"]) if r["steps"] else float("nan")
            xl = abs(r["Lf"] - linf[c][0]) / linf[c][0] if c in linf else float("nan")
            curves[c].append(dict(N=n, cost=r[a.time], fl=abs(fl), el=abs(el), ol=abs(ol), xl=xl))
            cs = "/".join(f"{w:.1f}" for w in r["cpus"])
            ws = "/".join(f"{w:.1f}" for w in r["walls"])
            own = len(Ns) > 1
            print(f"| {NAME[c]} | {n} | {r['particles']} | {r['steps']} | {cs} | {ws} | {1e3 * r['Lf']:.2f} | "
                  f"{100 * fl:+.2f} % | {100 * el:+.2f} % | " + (f"{100 * ol:+.2f} %" if own else "-") + " | "
                  f"{1e3 * r['Df']:.2f} | {100 * fd:+.2f} % | {100 * ed:+.2f} % | " +
                  (f"{100 * od:+.2f} %" if own else "-") + f" | {ups:.2f} |")
    print()
    # like for like: the whole bar in both codes. Spall's full bar costs `sym` x its quarter (measured at the
    # resolutions run both ways); LAMMPS' upper bar alone would cost about half the mirrored pair (a free wall).
    sym = [recs[("spall_full", n)][a.time] / recs[("spall", n)][a.time] for (c, n) in recs
           if c == "spall_full" and ("spall", n) in recs]
    sym = sum(sym) / len(sym) if sym else 4.0
    print(f"Spall full bar / quarter model, core-seconds: {sym:.2f}" + (" (measured)" if "spall_full" in codes
                                                                        else " (assumed: 4x the particles)"))
    for c, (lf, ns) in linf.items():
        print(f"{NAME[c]}: extrapolated Lf (Lf = Linf + a/N over N = {', '.join(map(str, ns))}) = {1e3 * lf:.3f} mm "
              f"({100 * (lf / LF_FEM - 1):+.2f} % vs the FE answer, "
              f"{100 * (lf / LF_EXP - 1):+.2f} % vs the experiment)")
    order = [a.reference] + [r for r in ("fem", "experiment", "own") if r != a.reference]
    for ref in order:
        targets = a.targets if (ref == a.reference and a.targets) else TARGETS[ref]
        print(f"core-seconds to reach |Lf error| against {REF_TITLE[ref]}" + (" [the reference]" if ref == a.reference
                                                                             else "") + ":")
        time_to_error(codes, curves, REF_KEY[ref], targets, sym)
    print("core-seconds to reach |Lf - own extrapolated Lf| / extrapolated Lf:")
    time_to_error(codes, curves, "xl", TARGETS["own"], sym)
    if a.png:
        plot(a, codes, curves, sym, order)


def plot(a, codes, curves, sym, order):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.6))
    sty = {"spall": ("C0", "o", "-"), "lammps": ("C3", "s", "-"), "spall_full": ("C0", "^", ":"),
           "spall_lagged": ("C2", "D", ":")}
    title = {"fem": f"|Lf - Lf_FE| / Lf_FE (FE answer of the model, {1e3 * LF_FEM:.2f} mm)",
             "experiment": f"|Lf - Lf_exp| / Lf_exp (experiment, {1e3 * LF_EXP:.2f} mm)",
             "own": "|Lf - Lf(finest N)| / Lf(finest N), own finest run"}
    for x, ref in zip(ax, order):
        key = REF_KEY[ref]
        for c in codes:
            col, mk, ls = sty[c]
            pts = curves[c][:-1] if ref == "own" else curves[c]
            if not pts:
                continue
            cs = [p["cost"] for p in pts]
            es = [max(p[key], 1e-4) for p in pts]
            x.loglog(cs, es, marker=mk, color=col, ls=ls, label=NAME[c])
            for p, e in zip(pts, es):
                x.annotate(f"N={p['N']}", (p["cost"], e), fontsize=7, xytext=(3, 3), textcoords="offset points")
            if c == "lammps":
                x.loglog([0.5 * q for q in cs], es, color=col, ls="--", lw=0.8,
                         label="LAMMPS cost / 2 (upper bar only: a free wall)")
            if c == "spall":
                x.loglog([sym * q for q in cs], es, color=col, ls="--", lw=0.8,
                         label=f"Spall cost x {sym:.2f} (whole bar)")
        if ref == "fem":
            x.axhline(0.059e-3 / LF_FEM, color="k", lw=0.6, ls=":", label="FE uncertainty (0.059 mm)")
        x.set_title(title[ref], fontsize=9)
        x.set_xlabel(f"core-seconds ({a.time} time of the whole process, 1 core, to 80 us)")
        x.grid(True, which="both", alpha=0.3)
        x.legend(fontsize=7)
    ax[0].set_ylabel("relative error of Lf")
    fig.suptitle("Copper Taylor bar 190 m/s, frictionless wall: error vs cost (one sitting, one core each)")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    print("wrote", a.png)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--spall", default="8,12,16,20")
    r.add_argument("--lammps", default="8,12,16")
    r.add_argument("--spall-full", default="", help="resolutions of the full Spall bar (after the pairs)")
    r.add_argument("--spall-lagged", default="",
                   help="resolutions of the quarter bar with the lagged rate (-material_copper_strain_rate_measure "
                        "plastic), for the record (after the pairs)")
    r.add_argument("--repeat", type=int, default=1)
    r.add_argument("--t-end", type=float, default=8e-5)
    r.add_argument("--json", default=JSON)
    p = sub.add_parser("report")
    p.add_argument("--json", default=JSON)
    p.add_argument("--png")
    p.add_argument("--time", choices=("cpu", "wall"), default="cpu",
                   help="core-seconds = the process's user+system CPU time (default) or its wall time")
    p.add_argument("--reference", choices=("fem", "experiment", "own"), default="fem",
                   help="the Lf the error is measured against for the time to solution at equal error: the converged "
                        "FE answer of the same model (default; spall.metrics.TAYLOR_FEM[(190, 'slip')]), the "
                        "experiment, or each code's own finest run; the other two are printed after it")
    p.add_argument("--targets", type=lambda s: [float(x) for x in s.split(",")],
                   help="Lf error targets for --reference (default fem 0.05,0.04,0.03,0.02,0.01; experiment "
                        "0.06,0.04,0.03; own 0.02,0.01,0.005)")
    a = ap.parse_args(argv)
    do_run(a) if a.cmd == "run" else do_report(a)


if __name__ == "__main__":
    main(sys.argv[1:])
