"""The design problem from Python (wri.optimise, wri.evaluate_design): the same evaluations, the same
optimum and the same printed numbers as `wri optimise`, statuses as enums, bad specs raise the
command line's message, the GIL is released, and a progress callback can stop the run."""
import json
import math

import pytest

import wri
from conftest import SOURCE, run_wri, ran_during

CATALOGUE = SOURCE / "apps" / "examples" / "typeB-hardening.json"
G = 9.80665


def small_spec(**changes):
    """A spec small enough for a test (two counts, a coarse band, few COBYLA steps)."""
    d = {"isolator": str(CATALOGUE), "mass_kg": 2.59, "viscous_Ns_per_m": 10.0, "isolator_counts": [3, 4],
         "scale": [0.3, 3.0], "preload_N": [0.0, 30.0], "band_hz": [5.0, 200.0], "frequencies": 40,
         "base_accel_g": [0.25, 1.0], "sag_max_m": 1e-3, "isolation_onset_max_hz": 80.0, "max_evaluations": 20,
         "scan": [4, 2]}
    d.update(changes)
    return d


def write_spec(tmp_path, d, name="spec.json"):
    p = tmp_path / name
    p.write_text(json.dumps(d, indent=2))
    return p


def rounding_zero(p, spec):
    """The command line prints a preload COBYLA leaves at rounding distance from 0 as 0."""
    return 0.0 if abs(p) <= 1e-12 * max(1.0, spec.preload_N[1]) else p


def cli_lines(res, spec, history_path, out_path):
    """What `wri optimise` prints, from the Python result (apps/cmd_optimise.cpp's formats)."""
    lines = []
    for c in res.counts:
        if c.feasible:
            b = c.best
            lines.append("n = {}: best peak |T| = {:.5g} at {:.4g} Hz (at the {:.4g} g level), scale {:.5g}, "
                         "preload {:.4g} N, sag {:.4g} mm, isolation from {:.4g} Hz; COBYLA: {}".format(
                             c.isolators, b.peak, b.peak_hz, b.peak_level_m_per_s2 / G, b.scale,
                             rounding_zero(b.preload_N, spec), b.sag_m * 1e3, b.onset_hz, c.optimiser))
        else:
            lines.append("n = {}: no feasible design (sag <= {:.4g} mm and isolation from <= {:.4g} Hz with a "
                         "bounded peak); COBYLA: {}".format(c.isolators, spec.sag_max_m * 1e3,
                                                           spec.isolation_onset_max_hz, c.optimiser))
    if res.status == wri.DesignStatus.OPTIMUM:
        b = res.best
        lines.append("optimum: {} isolators, scale {:.6g}, preload {:.6g} N: peak |T| = {:.6g} at {:.6g} Hz (at the "
                     "{:.4g} g level) ({} evaluations); system file {}, history {}".format(
                         b.isolators, b.scale, rounding_zero(b.preload_N, spec), b.peak, b.peak_hz,
                         b.peak_level_m_per_s2 / G, res.evaluations, out_path, history_path))
    return "".join(line + "\n" for line in lines)


def test_optimise_equals_the_command_line(tmp_path):
    spec_path = write_spec(tmp_path, small_spec())
    h, o = tmp_path / "h.csv", tmp_path / "o.json"
    p = run_wri("optimise", spec_path, "--history", h, "--out", o)
    spec = wri.design_spec(spec_path)
    res = wri.optimise(spec)
    assert res.status == wri.DesignStatus.OPTIMUM
    assert res.history_csv == h.read_text()                       # every evaluation, 10 digits
    assert res.optimum_json("spec.json") == o.read_text()         # the optimum, to the last bit (JSON doubles)
    assert cli_lines(res, spec, h, o) == p.stdout                 # every printed number, to its last digit
    assert res.best.feasible and res.best.sag_m <= spec.sag_max_m * (1 + 1e-5)
    assert len(res.history) == res.evaluations <= spec.evaluation_budget
    assert [c.isolators for c in res.counts] == [3, 4]
    # the optimum's System is the one the command line writes
    opt = res.optimum_system()
    cli_opt = wri.load(o)
    assert (opt.isolators, opt.mass_kg, opt.preload_m) == (cli_opt.isolators, cli_opt.mass_kg, cli_opt.preload_m)


def test_spec_from_a_dict_gives_the_same_result(tmp_path):
    spec_path = write_spec(tmp_path, small_spec(isolator_counts=[4], max_evaluations=10))
    a = wri.optimise(spec_path)
    b = wri.optimise(small_spec(isolator_counts=[4], max_evaluations=10))
    assert a.history_csv == b.history_csv


def test_evaluate_design_is_the_optimisers_evaluation(tmp_path):
    spec = wri.design_spec(small_spec(isolator_counts=[4], max_evaluations=5))
    res = wri.optimise(spec)
    for e in res.history[::4]:
        f = wri.evaluate_design(spec, e.isolators, e.scale, e.preload_N)
        assert (f.sag_m, f.onset_hz, f.peak, f.peak_hz, f.feasible) == (e.sag_m, e.onset_hz, e.peak, e.peak_hz,
                                                                        e.feasible)
    e = res.history[0]
    assert spec.static_deflection(e.isolators, e.scale, e.preload_N) == e.sag_m
    # the design's System swept as wri sweep does: its preload is the static deflection
    assert spec.system(e.isolators, e.scale, e.preload_N).preload_m == -e.sag_m


def test_no_feasible_design_is_a_status_and_matches_the_command_line(tmp_path):
    d = small_spec(isolator_counts=[3], sag_max_m=1e-7, max_evaluations=5)
    spec_path = write_spec(tmp_path, d)
    h, o = tmp_path / "h.csv", tmp_path / "o.json"
    p = run_wri("optimise", spec_path, "--history", h, "--out", o, check=False)
    assert p.returncode == 4 and not o.exists()
    spec = wri.design_spec(spec_path)
    res = wri.optimise(spec)
    assert res.status == wri.DesignStatus.NO_FEASIBLE_DESIGN
    assert res.best is None and res.optimum_json("spec.json") is None and res.optimum_system() is None
    assert not res.counts[0].feasible and res.counts[0].best is None
    assert res.history_csv == h.read_text()
    assert cli_lines(res, spec, h, o) == p.stdout
    assert not any(e.feasible for e in res.history)


@pytest.mark.parametrize("change", [{"mass_kg": -1}, {"scale": [2.0, 1.0]}, {"isolator_counts": [0]},
                                    {"band_hz": [5.0]}, {"unknown": 1}, {"frequencies": 2}])
def test_bad_spec_raises_the_command_lines_message(tmp_path, change):
    spec_path = write_spec(tmp_path, small_spec(**change), name="bad.json")
    p = run_wri("optimise", spec_path, "--history", tmp_path / "h.csv", "--out", tmp_path / "o.json", check=False)
    assert p.returncode == 3
    with pytest.raises(ValueError) as e:
        wri.design_spec(spec_path)
    assert p.stderr == "wri optimise: error: {}\n".format(e.value)
    with pytest.raises(ValueError) as e:                 # a dict: the message names `name` for the file
        wri.design_spec(small_spec(**change), name=str(spec_path))
    assert p.stderr == "wri optimise: error: {}\n".format(e.value)


def test_bad_design_arguments_raise():
    spec = wri.design_spec(small_spec())
    for args, word in [((0, 1.0, 0.0), "isolators"), ((3, -1.0, 0.0), "scale"), ((3, 1.0, math.nan), "preload_N")]:
        with pytest.raises(ValueError, match=word):
            wri.evaluate_design(spec, *args)


def test_optimise_releases_the_gil():
    """The main thread runs Python in the middle third of an optimisation (~0.3 s of C++) made in another
    thread (conftest.ran_during)."""
    spec = wri.design_spec(SOURCE / "apps" / "examples" / "optimise-typeB.json")
    assert ran_during(lambda: wri.optimise(spec))



def test_optimise_progress_and_stopping():
    spec = wri.design_spec(small_spec(isolator_counts=[3, 4], max_evaluations=10))
    calls = []
    res = wri.optimise(spec, progress=lambda d, t: calls.append((d, t)), progress_interval=0)
    n = res.evaluations
    assert calls[-1] == (n, n)
    assert all(t == spec.evaluation_budget for _, t in calls[:-1])
    done = [d for d, _ in calls]
    if done[-2:] == [n, n]:
        done.pop()           # the final call, after the last evaluation's (when the budget was not used up)
    assert done == list(range(1, n + 1))

    class Enough(Exception):
        pass

    seen = []

    def stop(d, t):
        seen.append(d)
        if d == 11:             # inside COBYLA of the first count (8 scan points, then COBYLA)
            raise Enough("stop at 11")

    with pytest.raises(Enough, match="stop at 11"):
        wri.optimise(spec, progress=stop, progress_interval=0)
    assert seen == list(range(1, 12))
    with pytest.raises(Enough):   # in the scan
        wri.optimise(spec, progress=lambda d, t: (_ for _ in ()).throw(Enough()), progress_interval=0)
    # rate-limited: a long interval leaves only the final call
    calls.clear()
    wri.optimise(spec, progress=lambda d, t: calls.append((d, t)), progress_interval=1e6)
    assert calls == [(n, n)]
    with pytest.raises(ValueError, match="progress_interval"):
        wri.optimise(spec, progress=print, progress_interval=-1)
    with pytest.raises(ValueError, match="progress"):
        wri.optimise(spec, progress=3)
