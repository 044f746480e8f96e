"""Shared bits of the verification scripts: import path and a result table.

Every check prints one row: quantity, measured value, reference, |error|, the
tolerance, the kind of comparison and PASS/FAIL.  ``Table.finish()`` prints a
summary and exits with status 1 if any check failed.
"""

import math
import os
import sys
import time

sys.dont_write_bytecode = True
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(_HERE, "..", "..", "python"))


def bisect(f, a, b, n=200):
    """root of f in [a, b] (f(a) f(b) <= 0) by n bisections"""
    for _ in range(n):
        m = 0.5 * (a + b)
        if f(a) * f(m) <= 0:
            b = m
        else:
            a = m
    return 0.5 * (a + b)


class Table:
    def __init__(self, title):
        self.title = title
        self.t0 = time.monotonic()
        self.failures = []
        self.n = 0
        self.current = ""
        print(f"#### {title}")

    def section(self, title):
        self.current = title
        print()
        print(f"== {title}")
        print(f"   {'quantity':<60} {'measured':>14} {'reference':>14} {'error':>10} {'tol':>10}  {'kind':<5} result")

    def _row(self, name, measured, ref, err, tol, kind, ok, detail=""):
        self.n += 1
        if not ok:
            self.failures.append(f"[{self.current}] {name}: measured {measured}"
                                 + (f", reference {ref}" if ref is not None else "")
                                 + (f", tol {tol}" if tol is not None else "")
                                 + (f" ({detail})" if detail else ""))

        def f(v):
            if isinstance(v, str):
                return v
            if v is None:
                return "-"
            return f"{v:.7g}"
        print(f"   {name:<60} {f(measured):>14} {f(ref):>14} {f(err):>10} {f(tol):>10}  {kind:<5} {'PASS' if ok else 'FAIL'}"
              + (f"  [{detail}]" if detail else ""), flush=True)
        return ok

    def rel(self, name, measured, ref, tol):
        """|measured - ref| <= tol |ref|"""
        err = abs(measured - ref) / abs(ref)
        return self._row(name, measured, ref, err, tol, "rel", math.isfinite(err) and err <= tol)

    def abs(self, name, measured, ref, tol):
        """|measured - ref| <= tol"""
        err = abs(measured - ref)
        return self._row(name, measured, ref, err, tol, "abs", math.isfinite(err) and err <= tol)

    def le(self, name, measured, bound):
        """measured <= bound"""
        return self._row(name, measured, None, None, bound, "<=", math.isfinite(measured) and measured <= bound)

    def lt(self, name, measured, bound):
        return self._row(name, measured, None, None, bound, "<", math.isfinite(measured) and measured < bound)

    def gt(self, name, measured, bound):
        """measured > bound"""
        return self._row(name, measured, None, None, bound, ">", math.isfinite(measured) and measured > bound)

    def eq(self, name, measured, ref):
        """exact equality (bitwise for floats)"""
        ok = measured == ref
        err = None
        if not isinstance(measured, str):
            try:
                err = abs(measured - ref)
            except TypeError:
                err = None
        return self._row(name, measured, ref, err, 0 if err is not None else "==", "==", ok)

    def true(self, name, ok, detail=""):
        """a boolean condition; ``detail`` is printed after the result"""
        return self._row(name, str(bool(ok)), "True", None, None, "bool", bool(ok), detail)

    def info(self, name, measured, ref=None):
        """printed only (no check)"""
        def f(v):
            return "-" if v is None else (v if isinstance(v, str) else f"{v:.7g}")
        print(f"   {name:<60} {f(measured):>14} {f(ref):>14} {'':>10} {'':>10}  info")

    def finish(self):
        wall = time.monotonic() - self.t0
        print()
        if self.failures:
            print(f"#### {self.title}: {len(self.failures)} of {self.n} checks FAILED ({wall:.1f} s):")
            for f in self.failures:
                print(f"     - {f}")
            sys.exit(1)
        print(f"#### {self.title}: all {self.n} checks passed ({wall:.1f} s)")
        sys.exit(0)


def write_scene(tag, text, name="scene.opts"):
    """write an options file into the fresh scratch directory ``tag`` (spall.run.fresh_dir) and return its path"""
    from spall.run import fresh_dir
    path = os.path.join(fresh_dir(tag, create=True), name)
    with open(path, "w") as fh:
        fh.write(text)
    return path
