"""python/examples run and give what they claim: the SciPy layout optimisation ends at a design that
meets the sag limit and is no worse than its start (and close to wri.optimise's optimum); the
matplotlib family writes a PNG (and an SVG) with one curve per level and prints the sweep's peaks."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import wri
from conftest import CASES, SOURCE

EXAMPLES = SOURCE / "python" / "examples"
SPEC = SOURCE / "apps" / "examples" / "optimise-typeB.json"
# SciPy's COBYLA from the middle of the box against wri's scan + COBYLA, same count and grid: a
# local search from another start may stop a little higher (1 % seen), not more than this.
OPTIMUM_TOLERANCE = 0.05
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(wri.__file__)))  # the wri the tests import


def run_example(name, *args):
    for module in ("scipy", "matplotlib"):
        try:
            __import__(module)
        except ImportError:
            pytest.fail("{} is missing: apt-get install python3-{} (.ci/deps)".format(module, module))
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                       cwd=SOURCE, env=dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=PACKAGE_DIR))
    assert p.returncode == 0, p.stderr + p.stdout
    return p.stdout


def test_scipy_design_meets_the_sag_limit_and_improves_on_its_start(tmp_path):
    out = tmp_path / "result.json"
    run_example("scipy_design.py", SPEC, "--counts", "4", "--frequencies", "60", "--maxiter", "30", "--out", out)
    r = json.loads(out.read_text())
    (count,) = r["counts"]
    start, best = count["start"], count["best"]
    assert start["feasible"] and best["feasible"]
    assert best["peak"] <= start["peak"]
    # checked here from the library, not from what the example says
    d = json.loads(SPEC.read_text())
    d.update(frequencies=60, isolator_counts=[4])
    spec = wri.design_spec(d, name=str(SPEC), base_dir=SPEC.parent)
    assert spec.static_deflection(4, best["scale"], best["preload_N"]) <= spec.sag_max_m
    e = wri.evaluate_design(spec, 4, best["scale"], best["preload_N"])
    assert e.feasible and e.peak == best["peak"] and e.sag_m == best["sag_m"]
    lo, hi = spec.scale
    assert lo <= best["scale"] <= hi and spec.preload_N[0] <= best["preload_N"] <= spec.preload_N[1]
    library = wri.optimise(spec).best
    assert best["peak"] <= library.peak * (1 + OPTIMUM_TOLERANCE)
    assert r["optimum"] == best


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_transmissibility_family_draws_every_level(tmp_path, suffix):
    out = tmp_path / ("family." + suffix)
    stdout = run_example("transmissibility_family.py", CASES / "typeB-masing23.json", "--levels", "3",
                         "--points", "80", "--out", out, "--dpi", "60")
    # the printed peaks are the sweep's reports
    levels = np.geomspace(0.01e-3, 0.5e-3, 3)
    r = wri.sweep(CASES / "typeB-masing23.json", levels, wri.grid(5, 150, 80, log=True))
    for rep in r.reports:
        assert "{}: peak |T| = {:.5g} at {:.5g} Hz".format(rep["level_text"], rep["peak_value"], rep["peak_hz"]) \
            in stdout
    assert "wrote {}".format(out) in stdout
    if suffix == "svg":
        text = out.read_text()
        assert text.lstrip().startswith("<?xml") and "<svg" in text and text.count("<path") > 10
        return
    import matplotlib.image
    import matplotlib.pyplot as plt
    img = matplotlib.image.imread(str(out))
    assert img.shape[:2] == (7 * 60, 8 * 60)          # figsize 8 x 7 in at --dpi 60
    rgb = img[..., :3]
    for colour in plt.cm.viridis(np.linspace(0.0, 0.9, 3)):
        near = np.all(np.abs(rgb - colour[:3]) < 0.06, axis=-1)
        assert near.sum() > 100, colour                # each level's curve is drawn
