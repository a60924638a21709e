"""wri.random: the run of ``wri random`` from Python. Its summary.json, psd.csv and
psd_monte_carlo.csv equal the files the command line writes for the same input (the wall time of
the Monte Carlo run aside); no self-consistent response is a status; bad input raises ValueError
with the command line's message; a progress callback can stop the Monte Carlo run; the GIL is
released."""
import json
import math

import numpy as np
import pytest

import wri
from conftest import CASES, run_wri, ran_during

PSD = "20:0.01,80:0.04,350:0.04,2000:0.007"


def without_wall_time(text):
    j = json.loads(text)
    if "monte_carlo" in j:
        j["monte_carlo"].pop("seconds")
    return j


def test_linearised_equals_the_command_line(tmp_path):
    case = CASES / "typeB-masing23.json"
    run_wri("random", case, "--psd", PSD, "--out", tmp_path / "o")
    r = wri.random(str(case), PSD)
    assert r.ok and r.status == wri.LinearisationStatus.CONVERGED
    assert r.summary_json() == (tmp_path / "o" / "summary.json").read_text()
    assert r.psd_csv() == (tmp_path / "o" / "psd.csv").read_text()
    s = r.solution
    assert s["three_sigma_deflection_m"] == 3.0 * s["rms_deflection_m"]
    assert json.loads(r.summary_json())["response_grms"] == s["response_grms"]
    assert len(r.frequency_hz) == len(r.response_g2_per_Hz) == len(r.deflection_m2_per_Hz) > 100
    assert r.monte_carlo is None and r.monte_carlo_status == wri.MonteCarloStatus.NOT_RUN


def test_monte_carlo_equals_the_command_line(tmp_path):
    case = CASES / "thesis-bilinear.json"
    args = ["--monte-carlo", "2", "--seed", "7", "--record", "2", "--transient", "0.5"]
    run_wri("random", case, "--psd", PSD, *args, "--out", tmp_path / "o")
    r = wri.random(case, PSD, monte_carlo=2, seed=7, record=2.0, transient=0.5)
    assert r.ok and r.monte_carlo_status == wri.MonteCarloStatus.COMPLETED
    assert without_wall_time(r.summary_json()) == without_wall_time((tmp_path / "o" / "summary.json").read_text())
    assert r.monte_carlo_csv() == (tmp_path / "o" / "psd_monte_carlo.csv").read_text()
    mc = r.monte_carlo
    value, low, high = mc["rms_deflection_m"]
    assert low <= value <= high and mc["realisations"] == 2
    assert math.isclose(sum(mc["deflection_band_shares"]), 1.0, rel_tol=1e-9)


def test_psd_from_arrays_equals_the_text():
    a = wri.psd(PSD)
    b = wri.psd([20, 80, 350, 2000], [0.01, 0.04, 0.04, 0.007])
    assert a.grms == b.grms and np.array_equal(a.frequency_hz, b.frequency_hz)
    # the closed-form mean square of the power-law segments, against a fine trapezoid in ln f
    f = np.geomspace(a.f_min, a.f_max, 4001)
    s = np.array([a.level(x) for x in f])
    ms = np.trapz(s * f, np.log(f))
    assert math.isclose(a.grms, math.sqrt(ms), rel_tol=1e-6)
    r1, r2 = wri.random(CASES / "typeB-masing23.json", a), wri.random(CASES / "typeB-masing23.json", b)
    assert r1.summary_json() == r2.summary_json()


def test_no_self_consistent_response_is_a_status(tmp_path):
    linear = {"mass_kg": 2.59, "isolators": 4, "isolator": {"model": "masing", "k_inf": 50000, "elements": []}}
    r = wri.random(linear, PSD)
    assert not r.ok and r.status == wri.LinearisationStatus.UNBOUNDED and r.solution is None
    assert "without bound" in r.message
    with pytest.raises(ValueError):
        r.summary_json()


def cli_error(*args):
    p = run_wri("random", *args, check=False)
    assert p.returncode in (2, 3), p.stderr
    return p.stderr


def test_bad_input_raises_the_command_lines_message(tmp_path):
    bw = CASES / "bouc-wen-benchmark.json"
    strong = "20:1e4,80:4e4,350:4e4,2000:7e3"
    err = cli_error(bw, "--psd", strong, "--out", tmp_path / "o")
    with pytest.raises(ValueError) as e:
        wri.random(str(bw), strong)
    assert err == "wri random: error: {}\n".format(e.value)
    table = CASES / "typeB-table.json"
    err = cli_error(table, "--psd", PSD, "--monte-carlo", "2", "--out", tmp_path / "o")
    with pytest.raises(ValueError) as e:
        wri.random(str(table), PSD, monte_carlo=2)
    assert err == "wri random: error: {}\n".format(e.value)
    for bad in ["20:0.01", "20:0.01,10:0.02", "20:abc,80:0.04"]:
        with pytest.raises(ValueError, match="psd"):
            wri.psd(bad)
    with pytest.raises(ValueError, match="2 realisations"):
        wri.random(CASES / "thesis-bilinear.json", PSD, monte_carlo=1)
    with pytest.raises(ValueError, match="no mass"):
        wri.random({"model": "masing", "k_inf": 50000, "elements": []}, PSD)
    assert not (tmp_path / "o").exists()


def test_progress_stops_the_monte_carlo_run():
    calls = []

    class Enough(Exception):
        pass

    def progress(done, total):
        calls.append((done, total))
        raise Enough()

    with pytest.raises(Enough):
        wri.random(CASES / "thesis-bilinear.json", PSD, monte_carlo=4, record=1.0, transient=0.5,
                   progress=progress, progress_interval=0.0)
    assert calls == [(1, 4)]
    seen = []
    r = wri.random(CASES / "thesis-bilinear.json", PSD, monte_carlo=3, record=1.0, transient=0.5,
                   progress=lambda d, t: seen.append((d, t)), progress_interval=0.0)
    assert r.ok and seen[-1] == (3, 3) and [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_random_releases_the_gil():
    """The main thread runs Python in the middle third of a Monte Carlo run made in another thread
    (conftest.ran_during)."""
    assert ran_during(lambda: wri.random(CASES / "thesis-bilinear.json", PSD, monte_carlo=2, record=4.0,
                                         transient=0.5))
