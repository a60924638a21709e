#!/usr/bin/env python3
"""A family of transmissibility curves of one system, drawn with matplotlib (notebook-style: run it
whole, or cell by cell in an editor that knows `# %%` cells).

The system's |X/Y| over frequency at several base amplitudes Y, from the iterative solver (as
`wri sweep`): stable solutions solid, the unstable middle branch of a fold dashed, each level's
peak (refined between grid points, from the sweep's report) marked, and the loss factor of the
isolators at the solution in a second panel. The softening of a wire rope isolator shows as the
resonance moving down with the level.

    PYTHONPATH=build/python python3 python/examples/transmissibility_family.py \\
        validation/cases/typeB-masing23.json --out family.png        (or family.svg)
    ... --levels 3 --points 80                                       (smaller, as the test runs it)

Prints one line per level (its peak and isolation onset, as `wri sweep --summary` reports them).
"""
# %% Setup: a backend without a display (the picture goes to a file)
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wri  # noqa: E402

ap = argparse.ArgumentParser(description="Transmissibility family of a system (matplotlib)")
ap.add_argument("system", nargs="?", default="validation/cases/typeB-masing23.json", help="a system file")
ap.add_argument("--levels", type=int, default=6, help="number of base amplitudes (default 6)")
ap.add_argument("--y-min", type=float, default=0.01e-3, help="smallest base amplitude [m] (default 0.01 mm)")
ap.add_argument("--y-max", type=float, default=0.5e-3, help="largest base amplitude [m] (default 0.5 mm)")
ap.add_argument("--freq", default="5:150:400", help="START:STOP:COUNT [Hz], log-spaced (default 5:150:400)")
ap.add_argument("--points", type=int, help="COUNT of --freq, shorter")
ap.add_argument("--out", default="transmissibility_family.png", help="PNG or SVG file (default %(default)s)")
ap.add_argument("--dpi", type=int, default=120)
args = ap.parse_args()

# %% The system and the sweep: one call for every level
system = wri.load(args.system)
start, stop, count = args.freq.split(":")
freq = wri.grid(float(start), float(stop), args.points or int(count), log=True)
levels = np.geomspace(args.y_min, args.y_max, args.levels)
r = wri.sweep(system, levels, freq, kind="base_displacement", solver="iterative", threads=2)
print(r)

# %% The picture: |T| (log) over f (log), one colour per level; loss factor below
colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(levels)))
fig, (ax, ax_eta) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
for level, colour, report in zip(levels, colours, r.reports):
    mine = r.level == level
    for branch in np.unique(r.branch[mine]):
        if branch < 0:
            continue  # frequencies without a solution: nothing to draw (their status says why)
        rows = mine & (r.branch == branch) & r.converged
        f, t, stable = r.frequency[rows], r.transmissibility[rows], r.stable[rows]
        ax.plot(f, np.where(stable, t, np.nan), "-", color=colour, lw=1.6,
                label="Y = {:.3g} mm".format(level * 1e3) if branch == 0 else None)
        if not stable.all():
            ax.plot(f, np.where(stable, np.nan, t), "--", color=colour, lw=1.0)
        ax_eta.plot(f, np.where(stable, r.loss_factor[rows], np.nan), "-", color=colour, lw=1.2)
    if report["peak_hz"] is not None and not report["peak_unbounded"]:
        ax.plot(report["peak_hz"], report["peak_value"], "o", color=colour, ms=5, mec="black", mew=0.6)
    print("{}: peak |T| = {} at {} Hz, isolation from {} Hz".format(
        report["level_text"], "{:.5g}".format(report["peak_value"]) if report["peak_value"] else "none",
        "{:.5g}".format(report["peak_hz"]) if report["peak_hz"] else "-",
        "{:.5g}".format(report["isolation_onset_hz"]) if report["isolation_onset_hz"] else "-"))
ax.axhline(1.0, color="grey", lw=0.8, ls=":")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_ylabel("transmissibility |X/Y|")
ax.set_title("{}: {} kg on {} isolators ({}), base displacement".format(
    system.name, system.mass_kg, system.isolators, system.model))
ax.legend(fontsize=8, title="solid: stable, dashed: unstable, o: peak", title_fontsize=8)
ax.grid(True, which="both", lw=0.3, alpha=0.5)
ax_eta.set_xlabel("frequency [Hz]")
ax_eta.set_ylabel("loss factor η")
ax_eta.grid(True, which="both", lw=0.3, alpha=0.5)
fig.tight_layout()

# %% Save
fig.savefig(args.out, dpi=args.dpi)
print("wrote", args.out)
sys.exit(0)
