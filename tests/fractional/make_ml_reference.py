"""Generate ``data/ml_reference.csv``: E_{a,b}(z) at 30 significant digits with mpmath.

Run: ``python tests/fractional/make_ml_reference.py`` (a few minutes). Method per point:

* the power series at working precision ``30 + |z|^(1/a) / ln 10`` digits (the largest term is
  about ``exp(|z|^(1/a))``) when ``|z|^(1/a) < 800``;
* otherwise (small ``a``, large ``|z|``) the inverse Laplace transform
  ``E_{a,b}(z) = L^-1[s^(a-b) / (s^a - z)](t = 1)`` by Talbot's method (``mpmath.invertlaplace``)
  at 45 digits.

Self-checks: at a = 1/2, b = 1 the result equals ``exp(z^2) erfc(-z)``; where both apply, the
series and Talbot agree to 28 digits.
"""

from __future__ import annotations

import csv
import pathlib

import mpmath as mp

A_VALUES = [0.1, 0.25, 0.5, 0.6, 0.75, 0.9, 0.95, 0.99, 1.0]
Z_VALUES = [0.0, -1e-3, -0.1, -0.5, -1.0, -1.5, -3.0, -7.0, -15.0, -30.0, -50.0]
DPS = 30


def ml_mp(z, a, b, dps=DPS):
    with mp.workdps(dps + 10):
        z = mp.mpf(z)
        a = mp.mpf(a)
        b = mp.mpf(b)
        if z == 0:
            return 1 / mp.gamma(b)
        big = abs(z) ** (1 / a)
        if big < 800:
            with mp.workdps(dps + 10 + int(big / 2.3)):
                s = mp.mpf(0)
                k = 0
                while True:
                    term = z**k / mp.gamma(a * k + b)
                    s += term
                    if k > big and abs(term) < mp.mpf(10) ** (-dps - 5) * abs(s):
                        break
                    k += 1
                return +s
        with mp.workdps(dps + 15):
            return mp.invertlaplace(lambda s: s ** (a - b) / (s**a - z), 1, method="talbot")


def main() -> None:
    for z in (-0.5, -3.0, -30.0, -50.0):
        ref = mp.exp(mp.mpf(z) ** 2) * mp.erfc(-mp.mpf(z))
        got = ml_mp(z, 0.5, 1.0)
        assert abs(got / ref - 1) < mp.mpf(10) ** (-DPS + 2), (z, got, ref)
    for a, b, z in ((0.25, 2.0, -3.0), (0.5, 0.5, -20.0), (0.9, 1.0, -50.0), (0.1, 1.0, -1.5)):
        with mp.workdps(DPS + 15):
            am, bm = mp.mpf(a), mp.mpf(b)
            tal = mp.invertlaplace(
                lambda s, am=am, bm=bm, z=z: s ** (am - bm) / (s**am - z), 1, method="talbot"
            )
        ser = ml_mp(z, a, b)
        assert abs(tal / ser - 1) < mp.mpf(10) ** (-DPS + 2), (a, b, z, tal, ser)
    rows = []
    for a in A_VALUES:
        for b in sorted({1.0, a, 2.0}):
            # plus both sides of the switch to the asymptotic series, |z|^(1/a) = 60
            edge = [-round(60.0**a * f, 6) for f in (0.99, 1.01)] if a < 1 else []
            for z in sorted(set(Z_VALUES + [e for e in edge if e >= -50.0]), reverse=True):
                v = ml_mp(z, a, b)
                rows.append((repr(a), repr(b), repr(z), mp.nstr(v, DPS, min_fixed=1, max_fixed=0)))
                print(a, b, z, rows[-1][-1], flush=True)
    path = pathlib.Path(__file__).with_name("data") / "ml_reference.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["a", "b", "z", "E_ab_z"])
        w.writerows(rows)


if __name__ == "__main__":
    main()
