#!/usr/bin/python3
"""Dynamic load balance with debris (not a test: prints numbers, asserts nothing).

    /usr/bin/python3 benchmarks/dynamic_balance.py [--K 6] [--ranks 2,4] [--imbalance 1.05] [--weights particles,pairs]
                                                   [--exe build/bin/spall]

The 6.7 km/s hypervelocity impact of examples/hypervelocity (Al sphere into an Al plate, quarter model, to 15 us)
at R/dx = K (examples/hypervelocity/make_scene.py K; K = 6: 2532 particles), run to the end on each rank count
(oversubscribed when there are more ranks than cores) with -partition_imbalance X and each -partition_weight W
(particles: METIS balances the particles per rank; pairs: the interacting pairs of the last RHS, the work; both: the
two as METIS constraints; the runs go weight by weight, one at a time). Prints per run: the load
imbalance max/mean over the ranks per step (particles, which the partitioner balances, and interacting pairs, the
work of the pair loops: mean over the steps and largest), the repartitions, and the time of the imbalance-triggered
repartitions (event SpallRepartition: keys, counts, METIS, migration) as a share of the run's time stepping
(TSStep + rebuilds), from -log_view (slowest rank). Targets of issue 11: imbalance <= 1.05 and repartitioning
<= 5 % of the run time.
"""
import argparse, os, re, subprocess, sys, time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def ev(log, name):
    m = re.search(r"^%s\s+(\d+)\s+\S+\s+(\S+)" % name, log, re.M)
    return (int(m.group(1)), float(m.group(2))) if m else (0, 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--K", type=int, default=6, help="sphere radius / spacing")
    ap.add_argument("--ranks", default="2,4")
    ap.add_argument("--imbalance", type=float, default=1.05, help="-partition_imbalance")
    ap.add_argument("--weights", default="particles,both", help="comma list of -partition_weight values")
    ap.add_argument("--tmax", type=float, default=15e-6)
    ap.add_argument("--exe", default=os.path.join(root, "build/bin/spall"))
    ap.add_argument("--workdir", default=os.path.join(root, "build/dynamic_balance"))
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    scene = os.path.join(a.workdir, f"hvi_K{a.K}.opts")
    subprocess.run(["/usr/bin/python3", os.path.join(root, "examples/hypervelocity/make_scene.py"), str(a.K), scene], check=True,
                   capture_output=True)
    flags = ["--oversubscribe", "--bind-to", "none"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    print(f"dynamic_balance.py K = {a.K}, -partition_imbalance {a.imbalance}, to t = {a.tmax:g} s; load {loadavg()}")
    for np, wt in [(int(r), w) for r in a.ranks.split(",") for w in a.weights.split(",")]:
        cmd = ["mpiexec", *flags, "-n", str(np), a.exe, "-options_file", scene, "-ts_max_time", str(a.tmax), "-output", "0",
               "-progress_interval", "0", "-partition_imbalance", str(a.imbalance), "-partition_weight", wt, "-log_view"]
        la, t0 = loadavg(), time.time()
        out = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
        wall = time.time() - t0
        if out.returncode:
            sys.exit(f"run failed: {' '.join(cmd)}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}")
        log = out.stdout
        st = re.search(r"statistics: (\d+) RHS evaluations, (\d+) rebuilds, (\d+) repartitions.*?load imbalance per step (\S+) "
                       r"mean (\S+) largest, interacting pairs (\S+) mean (\S+) largest, (\d+) particles migrated", log)
        n = re.search(r"Spall \S+: (\d+) particles", log).group(1)
        steps = re.findall(r"done step\s+(\d+)", log)
        nrep = len(re.findall(r"^\s*repartition \d+:", log, re.M))
        ts, rb, rp = ev(log, "TSStep"), ev(log, "SpallRebuild"), ev(log, "SpallRepartition")
        run = ts[1] + rb[1]
        nstep = int(steps[-1]) if steps else 0
        print(f"== {np} ranks, -partition_weight {wt}: {n} particles, {steps[-1] if steps else '?'} steps, {st.group(1)} RHS, {st.group(2)} rebuilds; "
              f"wall {wall:.1f} s; load before/after {la} / {loadavg()}")
        print(f"   {cmd[0]} ... {' '.join(cmd[len(flags) + 3:])}")
        print(f"   load imbalance max/mean per step: particles {st.group(4)} mean, {st.group(5)} largest; interacting "
              f"pairs {st.group(6)} mean, {st.group(7)} largest; {st.group(8)} particles migrated")
        print(f"   repartitions for imbalance: {nrep} (partitions in all: {st.group(3)}); their time {rp[1]:.3f} s of "
              f"{run:.2f} s time stepping = {100 * rp[1] / run:.2f} %; time stepping per step {1e3 * run / max(nstep, 1):.2f} ms")


if __name__ == "__main__":
    main()
