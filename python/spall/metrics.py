"""Accuracy metrics of a finished Spall run, for speed-versus-accuracy studies (spall.study).

A metric is a function ``f(run, **params) -> dict`` of named float values measured from the run's
snapshots and diagnostics (read with spall.io); ``run`` is a :class:`Run`.  Each registered metric names
its *error* value, the one a study minimises (the others are written to the study's CSV next to it).
Register your own with :func:`register`, or give ``path/to/file.py:function`` as the metric name (the
function then returns a dict; name its error value with the study's ``error`` key).

Shipped metrics (the references are the published solutions the verification tests use):

``riemann``       L1 of density, velocity and pressure against the exact Riemann solution (Toro 1999,
                  ch. 4; spall.riemann), ``L1_rho``, ``L1_u``, ``L1_p`` (error: ``L1_rho``).
``sedov``         Sedov-Taylor shock radius (peak of the radially binned density) and peak post-shock
                  density against R = xi0 (E t^2/rho0)^(1/(nu+2)) and rho0 (gamma+1)/(gamma-1) (Sedov 1959;
                  spall.analytic): ``R_err``, ``rho_peak_err``, and ``L1_rho_rel``, the relative L1 of the
                  density against the similarity profile over r < 1.5 R (error: ``R_err``).
``noh``           Noh (1987) post-shock density: mean and max |rho/rho2 - 1| behind the shock inside the
                  window, and L1 of rho over the window (error: ``post_err``).
``elastic_wave``  speed of a longitudinal elastic front between two snapshots against a given reference
                  speed, e.g. c_L = sqrt((K + 4G/3)/rho) (error: ``speed_err``).
``taylor``        final length Lf and impact-face diameter Df of a Taylor bar against the Johnson & Cook
                  (1983) experiment (as quoted by Zerilli & Armstrong 1987), quarter 3D or axisymmetric
                  model (error: ``Lf_err``).
``spall_depth``   depth of the spall plane (damage-weighted mean initial position of the particles with
                  D >= 0.5) below a free surface, against a given depth (error: ``depth_err``).
``energy_drift``  relative drift of the total energy |E(t_end) - E(0)| / (|K0| + |U0|) and its maximum over
                  the run; needs no reference (error: ``energy_drift``).

Every metric's result also carries ``t_end`` (time of the snapshot it used).
"""

import importlib.util
import math
import os

import numpy as np

from .io import list_snapshots, read_diagnostics, read_snapshot
from . import analytic
from .riemann import RiemannProblem

__all__ = ["Run", "register", "get_metric", "METRICS", "l1_profile", "energy_drift"]


class Run:
    """What a metric sees of a finished run: its output directory and prefix, the snapshot paths,
    cached snapshots and diagnostics, the run's stdout and its option tokens."""

    def __init__(self, outdir, prefix, stdout="", options=(), scene=None):
        self.outdir = outdir
        self.prefix = prefix
        self.stdout = stdout
        self.options = [str(o) for o in options]
        self.scene = scene
        self._snaps = None
        self._cache = {}
        self._diag = None

    @property
    def snapshots(self):
        if self._snaps is None:
            self._snaps = list_snapshots(self.outdir, self.prefix)
        return self._snaps

    def snapshot(self, i):
        """snapshot number i (negative counts from the end), read once"""
        path = self.snapshots[i]
        if path not in self._cache:
            self._cache[path] = read_snapshot(path)
        return self._cache[path]

    def first(self):
        return self.snapshot(0)

    def last(self):
        return self.snapshot(-1)

    def at_time(self, t, tol=1e-9):
        """the snapshot whose time is closest to t (KeyError if none is within tol relative)"""
        best = None
        for i in range(len(self.snapshots)):
            s = self.snapshot(i)
            if best is None or abs(s["time"] - t) < abs(best["time"] - t):
                best = s
        if best is None or abs(best["time"] - t) > tol * max(1.0, abs(t)):
            raise KeyError(f"no snapshot at t = {t} in {self.outdir}")
        return best

    @property
    def diagnostics(self):
        if self._diag is None:
            self._diag = read_diagnostics(os.path.join(self.outdir, f"{self.prefix}_diagnostics.csv"))
        return self._diag

    def option(self, key, default=None):
        """the value of option ``key`` (e.g. '-sph_hfact'): the last one among the run's tokens, else the
        scene file's (comments after '#' ignored), else default"""
        toks = []
        if self.scene and os.path.exists(self.scene):
            with open(self.scene) as fh:
                for line in fh:
                    toks += line.split("#", 1)[0].split()
        toks += self.options
        val = default
        for i, tok in enumerate(toks):
            if tok == key and i + 1 < len(toks):
                val = toks[i + 1]
        return val


METRICS = {}


def register(name, error):
    """decorator: register ``f(run, **params)`` as metric ``name`` whose error value is ``error``"""
    def deco(f):
        f.metric_name = name
        f.error = error
        METRICS[name] = f
        return f
    return deco


def get_metric(name):
    """a registered metric, or ``file.py:function`` loaded from a file (error value: attribute ``error``
    of the function if set, else None: the study must name it)"""
    if name in METRICS:
        return METRICS[name]
    if ":" in name:
        path, func = name.rsplit(":", 1)
        spec = importlib.util.spec_from_file_location(os.path.splitext(os.path.basename(path))[0], path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        f = getattr(mod, func)
        if not hasattr(f, "error"):
            f.error = None
        return f
    raise KeyError(f"unknown metric {name!r}: registered {sorted(METRICS)} (or give file.py:function)")


# ------------------------------------------------------------------------------------------- helpers
def l1_profile(x, q, exact, a, b, npoints=200001):
    """int_a^b |q(x) - exact(x)| dx with the particle values interpolated linearly between the particle
    positions (held constant beyond the outermost ones) onto a uniform grid of npoints, trapezoid rule
    (the quadrature of tests/verification/test_sod.py: the exact discontinuities are resolved to
    (b - a)/npoints)."""
    o = np.argsort(x, kind="stable")
    xf = np.linspace(a, b, npoints)
    qf = np.interp(xf, np.asarray(x)[o], np.asarray(q)[o])
    return float(np.trapz(np.abs(qf - exact(xf)), xf))


def energy_drift(diag):
    """(final, max) of |E(t) - E(0)| / (|K0| + |U0|) from a diagnostics dict"""
    E = np.asarray(diag["total_energy"], dtype=float)
    scale = abs(float(diag["kinetic_energy"][0])) + abs(float(diag["internal_energy"][0]))
    if scale == 0:
        scale = max(abs(float(E[0])), 1e-300)
    d = np.abs(E - E[0]) / scale
    return float(d[-1]), float(d.max())


# ------------------------------------------------------------------------------------------- metrics
@register("riemann", error="L1_rho")
def riemann(run, rhoL=1.0, uL=0.0, pL=1.0, rhoR=0.125, uR=0.0, pR=0.1, gamma=1.4, x0=0.5,
            window=(0.0, 1.0), npoints=200001):
    """L1 norms over ``window`` of rho, u and p of the last snapshot (1D) against the exact solution of
    the Riemann problem (rhoL, uL, pL | rhoR, uR, pR) with the diaphragm at x0 (defaults: Sod)."""
    s = run.last()
    rp = RiemannProblem(rhoL, uL, pL, rhoR, uR, pR, gamma, x0)
    t = s["time"]
    x = s["position"][:, 0]
    a, b = float(window[0]), float(window[1])
    out = {"t_end": t}
    for name, q, k in (("L1_rho", s["density"], 0), ("L1_u", s["velocity"][:, 0], 1), ("L1_p", s["pressure"], 2)):
        out[name] = l1_profile(x, q, lambda xf, k=k: rp.sample(xf, t)[k], a, b, npoints)
    return out


@register("sedov", error="R_err")
def sedov(run, E=1.0, rho0=1.0, gamma=1.4, nu=None, center=None, dr=None):
    """Shock radius (centre of the radial bin of largest mean density, bins of width dr from r = 0; the
    method of tests/verification/test_sedov.py) and the peak binned density, against Sedov's R and
    rho0 (gamma+1)/(gamma-1).  nu defaults to the snapshot's dimension, dr to the median initial
    particle spacing estimated from h (h / hfact is not known: dr = median h / 1.3), center to 0."""
    s = run.last()
    dim = s["dimension"]
    nu = dim if nu is None else int(nu)
    c = np.zeros(dim) if center is None else np.asarray(center, dtype=float)[:dim]
    r = np.sqrt(np.sum((s["position"] - c) ** 2, axis=1))
    rho = s["density"]
    if dr is None:
        s0 = run.first()
        dr = float(np.median(s0["smoothing_length"])) / float(run.option("-sph_hfact", 1.2))
    R = analytic.sedov_shock_radius(s["time"], E, rho0, gamma, nu)
    rho2 = analytic.sedov_post_shock_density(rho0, gamma)
    edges = np.arange(0.0, r.max() + dr, dr)
    idx = np.digitize(r, edges) - 1
    cnt = np.bincount(idx, minlength=len(edges))
    tot = np.bincount(idx, weights=rho, minlength=len(edges))
    with np.errstate(invalid="ignore", divide="ignore"):
        mb = tot / cnt
    k = int(np.nanargmax(mb))
    r_peak = 0.5 * (edges[k] + edges[min(k + 1, len(edges) - 1)]) if k + 1 < len(edges) else edges[k]
    # relative L1 of the density against the similarity profile over r < 1.5 R (particle-volume sums
    # sum V_i |rho_i - rho_exact(r_i)| / sum V_i rho_exact(r_i), V_i = m_i/rho_i): radius and
    # density errors in one number that falls with the resolution (the binned peak is quantised by dr)
    w = r < 1.5 * R
    ex = analytic.sedov_profile(r[w], s["time"], E, rho0, gamma, nu)["rho"]
    V = s["mass"][w] / rho[w]
    l1 = float(np.sum(V * np.abs(rho[w] - ex)) / np.sum(V * ex))
    return {"t_end": s["time"], "R": float(r_peak), "R_ref": float(R), "R_err": abs(r_peak - R) / R,
            "rho_peak": float(mb[k]), "rho_peak_err": abs(float(mb[k]) - rho2) / rho2, "L1_rho_rel": l1}


@register("noh", error="post_err")
def noh(run, gamma=5.0 / 3.0, nu=None, window=(0.05, 0.35), u0=1.0, rho0=1.0):
    """Post-shock density of the Noh problem: mean and max of |rho/rho2 - 1| over the particles in
    [window[0], r_shock - 2h] (r_shock = u0 (gamma-1) t/2, h the median smoothing length there), and the
    particle-volume sum of V |rho - rho_exact| over the window (spall.analytic.noh_solution; in a
    symmetric octant or quadrant model it is the L1 norm over the modelled part)."""
    s = run.last()
    dim = s["dimension"]
    nu = dim if nu is None else int(nu)
    t = s["time"]
    r = np.sqrt(np.sum(s["position"] ** 2, axis=1))
    rho, h, m = s["density"], s["smoothing_length"], s["mass"]
    rs = analytic.noh_shock_radius(t, gamma, u0)
    rho2 = analytic.noh_post_shock(gamma, nu, rho0, u0)["rho"]
    near = np.abs(r - rs) < 0.1 * rs
    hs = float(np.median(h[near])) if near.any() else float(np.median(h))
    sel = (r >= window[0]) & (r <= rs - 2 * hs)
    dev = np.abs(rho[sel] / rho2 - 1.0) if sel.any() else np.array([np.nan])
    w = (r >= window[0]) & (r <= window[1])
    exact = analytic.noh_solution(r[w], t, gamma, nu, rho0, u0)[0]
    l1 = float(np.sum(m[w] / rho[w] * np.abs(rho[w] - exact)))  # particle-volume sum over the window
    return {"t_end": t, "post_err": float(np.mean(dev)), "post_err_max": float(np.max(dev)), "L1_rho": l1,
            "r_shock_ref": float(rs)}


def _front(x, v, level, side):
    """x where v crosses level: side +1 the outermost downward crossing at x > 0, -1 the innermost at x < 0"""
    o = np.argsort(x, kind="stable")
    x, v = x[o], v[o]
    if side > 0:
        idx = np.where((v[:-1] >= level) & (v[1:] < level) & (x[1:] > 0))[0]
        i = idx[-1] if len(idx) else None
    else:
        idx = np.where((v[:-1] >= level) & (v[1:] < level) & (x[:-1] < 0))[0]
        i = idx[0] if len(idx) else None
    if i is None:
        return float("nan")
    return float(x[i] + (level - v[i]) * (x[i + 1] - x[i]) / (v[i + 1] - v[i]))


@register("elastic_wave", error="speed_err")
def elastic_wave(run, c_ref, dv, t1, t2):
    """Speed of the right-going front of a 1D velocity step (the left half moving at dv into the right half
    at rest, interface at x = 0): where v crosses dv/4, between the snapshots at t1 and t2 (the start-up
    offset cancels; the method of tests/verification/test_elastic_wave.py), against c_ref."""
    xs = []
    for t in (t1, t2):
        s = run.at_time(t)
        xs.append(_front(s["position"][:, 0], s["velocity"][:, 0], 0.25 * dv, +1))
    c = (xs[1] - xs[0]) / (t2 - t1)
    return {"t_end": t2, "speed": c, "speed_err": abs(c - c_ref) / c_ref}


#: Johnson & Cook (1983) Taylor tests as quoted by Zerilli & Armstrong (1987): v -> (Lf, Df) [m]
TAYLOR_EXPERIMENT = {130: (19.56e-3, 9.91e-3), 146: (18.69e-3, 10.67e-3), 190: (16.21e-3, 13.56e-3)}
TAYLOR_D0, TAYLOR_L0 = 7.62e-3, 25.4e-3
# The converged answer of the same material model (Johnson-Cook 1983 constants, Mie-Grueneisen, share/materials/
# copper.opts) with the consistent rate, from an independent axisymmetric Lagrangian finite-element code
# (tests/verification/fem_taylor.py; examples/taylor_bar/README.md "Independent finite-element reference"):
# (v, wall) -> (Lf, Df) in m, wall "mu0.3" = Coulomb friction 0.3 (the scenes' -contact_friction 0.3), "slip" =
# frictionless. Uncertainties (Richardson): Lf <= 0.06 mm, Df <= 0.15 mm.
TAYLOR_FEM = {(130, "mu0.3"): (20.767e-3, 9.826e-3), (146, "mu0.3"): (19.958e-3, 10.335e-3), (190, "mu0.3"): (17.649e-3, 12.322e-3),
              (130, "slip"): (20.687e-3, 11.384e-3), (190, "slip"): (17.366e-3, 14.910e-3)}


@register("taylor", error="Lf_err")
def taylor(run, v, dx=None, body=0, axisymmetric=None, reference="experiment", wall="mu0.3"):
    """Final length and impact-face diameter of the copper Taylor bar (examples/taylor_bar/measure.py's
    definitions: Lf = max z - min z + dz, Df = the caliper width of the lowest layer + dx, with
    dz = L0/round(L0/dx)), 3D quarter model (z = axis, symmetry planes x = 0, y = 0) or axisymmetric
    (x = r, y = z), at v = 130, 146 or 190 m/s against the experiment (reference="experiment") or against the
    converged finite-element answer of the same model (reference="fem", TAYLOR_FEM, for the wall condition
    ``wall``). Lf_exp_err and Df_exp_err are always against the experiment."""
    s = run.last()
    dim = s["dimension"]
    axisymmetric = (dim == 2) if axisymmetric is None else bool(axisymmetric)
    if dx is None:  # the lattice spacing of the initial bar (a -spacing_scale of a preset included)
        s0 = run.first()
        x0 = s0["position"][s0["body"] == body]
        u = np.unique(np.round(x0[:, 0], 12))
        dx = float(np.median(np.diff(u))) if len(u) > 1 else float(run.option("-body_bar_spacing"))
    dz = TAYLOR_L0 / round(TAYLOR_L0 / dx)
    x = s["position"][s["body"] == body]
    z = x[:, 1] if axisymmetric else x[:, 2]
    face = z < z.min() + dx
    lf = float(z.max() - z.min() + dz)
    if axisymmetric:
        df = float(2 * (x[face, 0].max() + 0.5 * dx))
    else:
        df = float(np.mean([2 * (x[face, a].max() + 0.5 * dx) for a in (0, 1)]))
    lexp, dexp = TAYLOR_EXPERIMENT[int(round(float(v)))]
    if reference == "experiment":
        lref, dref = lexp, dexp
    elif reference == "fem":
        lref, dref = TAYLOR_FEM[(int(round(float(v))), wall)]
    else:
        raise ValueError(f"taylor metric: reference {reference!r} is neither 'experiment' nor 'fem'")
    return {"t_end": s["time"], "Lf": lf, "Df": df, "Lf_err": abs(lf - lref) / lref, "Df_err": abs(df - dref) / dref,
            "Lf_exp_err": abs(lf - lexp) / lexp, "Df_exp_err": abs(df - dexp) / dexp}


@register("spall_depth", error="depth_err")
def spall_depth(run, surface, depth, t_eval, body=1, dmin=0.5):
    """Depth below the free surface x = ``surface`` of the damage-weighted mean initial x of the particles
    of ``body`` with D >= dmin in the snapshot at t_eval (tests/verification/test_spall.py), against
    ``depth``; NaN if no particle is damaged."""
    s0 = run.first()
    s = run.at_time(t_eval, tol=1e-6)
    x0 = s0["position"][:, 0]
    D = s["damage"]
    zone = (s0["body"] == body) & (D >= dmin)
    if not zone.any():
        return {"t_end": s["time"], "depth": float("nan"), "depth_err": float("nan")}
    xs = float(np.sum(D[zone] * x0[zone]) / np.sum(D[zone]))
    d = surface - xs
    return {"t_end": s["time"], "depth": d, "depth_err": abs(d - depth) / depth}


@register("energy_drift", error="energy_drift")
def energy_drift_metric(run):
    """|E(t_end) - E(0)| / (|K0| + |U0|) and its maximum over the run, from the diagnostics CSV"""
    d = run.diagnostics
    fin, mx = energy_drift(d)
    return {"t_end": float(d["time"][-1]), "energy_drift": fin, "energy_drift_max": mx}
