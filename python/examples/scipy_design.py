#!/usr/bin/env python3
"""Isolator layout by SciPy: the number of isolators, their size and a static preload that give the
lowest peak transmissibility subject to a sag limit, with scipy.optimize driving wri.

The design problem is the one of `wri optimise` (README "wri optimise"; docs/python.md): a payload
on n identical isolators from a catalogue whose backbone is scaled in force by s, with an extra
static preload P. For each n of the spec, scipy.optimize.minimize (COBYLA) varies (ln s, P) to

    minimise   peak |T| over the band and the levels       (wri.evaluate_design(...).objective)
    subject to static sag(n, s, P) <= sag_max               (spec.static_deflection: no sweep)
               isolation onset <= isolation_onset_max_hz     (from the same evaluation)
               s and P inside the spec's box

starting from the middle of the box, and the best count wins. Each evaluation is one call into
the C++ library (the GIL released; a few ms for the example spec).

    PYTHONPATH=build/python python3 python/examples/scipy_design.py apps/examples/optimise-typeB.json
    ... --counts 3,4 --frequencies 60 --maxiter 40 --out result.json    (smaller, as the test runs it)

Prints the start and the optimum of every count and writes (with --out) a JSON file with both.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
from scipy.optimize import minimize

import wri

NO_ISOLATION = 1e3  # the constraint value of a design that isolates nowhere in the band


def optimise_count(spec, n, maxiter):
    """COBYLA over x = (ln s, P / P_max) for n isolators; returns (start, best) DesignEvaluations."""
    (s_lo, s_hi), (p_lo, p_hi) = spec.scale, spec.preload_N
    p_span = max(p_hi - p_lo, 1e-12)
    cache = {}

    def design(x):
        scale = math.exp(min(max(x[0], math.log(s_lo)), math.log(s_hi)))  # COBYLA may step just outside
        preload = min(max(p_lo + x[1] * p_span, p_lo), p_hi)
        return scale, preload

    def evaluate(x):
        key = tuple(np.round(x, 15))
        if key not in cache:
            cache[key] = wri.evaluate_design(spec, n, *design(x))
        return cache[key]

    def sag_margin(x):          # >= 0 when the sag limit holds (cheap: no sweep)
        scale, preload = design(x)
        return 1.0 - spec.static_deflection(n, scale, preload) / spec.sag_max_m

    def onset_margin(x):        # >= 0 when the band is isolated from the required frequency up
        e = evaluate(x)
        return 1.0 - e.onset_hz / spec.isolation_onset_max_hz if math.isfinite(e.onset_hz) else -NO_ISOLATION

    constraints = [{"type": "ineq", "fun": sag_margin}, {"type": "ineq", "fun": onset_margin},
                   {"type": "ineq", "fun": lambda x: x[0] - math.log(s_lo)},
                   {"type": "ineq", "fun": lambda x: math.log(s_hi) - x[0]},
                   {"type": "ineq", "fun": lambda x: x[1]}, {"type": "ineq", "fun": lambda x: 1.0 - x[1]}]
    x0 = np.array([0.5 * (math.log(s_lo) + math.log(s_hi)), 0.5 if p_hi > p_lo else 0.0])
    start = evaluate(x0)
    res = minimize(lambda x: evaluate(x).objective, x0, method="COBYLA", constraints=constraints,
                   options={"maxiter": maxiter, "rhobeg": 0.25, "tol": 1e-4})
    # COBYLA's last point is not always its best feasible one: keep the best feasible evaluation.
    feasible = [e for e in cache.values() if e.feasible]
    best = min(feasible, key=lambda e: e.peak) if feasible else None
    return start, best, len(cache), res.message


def as_dict(e):
    if e is None:
        return None
    return {"isolators": e.isolators, "scale": e.scale, "preload_N": e.preload_N, "sag_m": e.sag_m,
            "onset_hz": e.onset_hz if math.isfinite(e.onset_hz) else None,
            "peak": e.peak if math.isfinite(e.peak) else None, "peak_hz": e.peak_hz if e.bounded else None,
            "feasible": e.feasible}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", help="a wri optimise spec file (e.g. apps/examples/optimise-typeB.json)")
    ap.add_argument("--counts", help="isolator counts to try, e.g. 3,4 (default: the spec's)")
    ap.add_argument("--frequencies", type=int, help="frequencies over the band (default: the spec's)")
    ap.add_argument("--maxiter", type=int, default=80, help="COBYLA iterations per count (default 80)")
    ap.add_argument("--out", help="write the start and optimum of every count here (JSON)")
    a = ap.parse_args(argv)

    d = json.load(open(a.spec))
    if a.frequencies:
        d["frequencies"] = a.frequencies
    if a.counts:
        d["isolator_counts"] = [int(c) for c in a.counts.split(",")]
    spec = wri.design_spec(d, name=a.spec, base_dir=os.path.dirname(os.path.abspath(a.spec)))
    print("{}: sag <= {:.4g} mm, isolation from <= {:.4g} Hz, peak |T| over {}-{} Hz at {} levels".format(
        spec.name, spec.sag_max_m * 1e3, spec.isolation_onset_max_hz, *spec.band_hz, len(spec.base_accel_m_per_s2)))

    results = []
    for n in spec.isolator_counts:
        start, best, evaluations, message = optimise_count(spec, n, a.maxiter)
        results.append({"isolators": n, "start": as_dict(start), "best": as_dict(best), "evaluations": evaluations,
                        "optimiser": message})
        if best is None:
            print("n = {}: no feasible design in {} evaluations ({})".format(n, evaluations, message))
        else:
            print("n = {}: start peak |T| {:.5g} ({}), best {:.5g} at {:.4g} Hz: scale {:.5g}, preload {:.4g} N, "
                  "sag {:.4g} mm, isolation from {:.4g} Hz ({} evaluations)".format(
                      n, start.peak, "feasible" if start.feasible else "infeasible", best.peak, best.peak_hz,
                      best.scale, best.preload_N, best.sag_m * 1e3, best.onset_hz, evaluations))
    found = [r for r in results if r["best"]]
    optimum = min(found, key=lambda r: r["best"]["peak"]) if found else None
    if optimum:
        b = optimum["best"]
        print("optimum: {} isolators, scale {:.6g}, preload {:.6g} N: peak |T| = {:.6g} at {:.6g} Hz".format(
            b["isolators"], b["scale"], b["preload_N"], b["peak"], b["peak_hz"]))
    else:
        print("no feasible design", file=sys.stderr)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"spec": a.spec, "sag_max_m": spec.sag_max_m,
                       "isolation_onset_max_hz": spec.isolation_onset_max_hz, "counts": results,
                       "optimum": optimum["best"] if optimum else None}, f, indent=2)
    return 0 if optimum else 4


if __name__ == "__main__":
    sys.exit(main())
