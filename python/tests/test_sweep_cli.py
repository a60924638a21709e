"""The Python sweep equals `wri sweep`: the same CSV bytes, every number to the last printed digit,
the same status column and the same --summary text."""
import csv
import io
import math

import numpy as np
import pytest

import wri
from conftest import CASES, run_wri

G = wri.STANDARD_GRAVITY

# (system file, wri sweep arguments, wri.sweep keyword arguments); grids as the CLI's --freq
CASES_CLI = [
    ("typeB-masing23.json", ["--base-amplitude", "0.035e-3,0.075e-3,0.3e-3", "--freq", "5:100:120:log"],
     dict(levels=[0.035e-3, 0.075e-3, 0.3e-3], freq=wri.grid(5, 100, 120, log=True))),
    ("typeB-masing23.json", ["--base-accel", "0.5g,2g", "--freq", "8:80:60"],
     dict(levels=[0.5 * G, 2 * G], kind="base_acceleration", freq=wri.grid(8, 80, 60))),
    ("typeB-masing23.json", ["--force", "1,5", "--freq", "5:100:50:log", "--method", "fixed-point"],
     dict(levels=[1, 5], kind="force", freq=wri.grid(5, 100, 50, log=True), method="fixed-point")),
    ("thesis-bilinear.json", ["--solver", "hbm", "--harmonics", "9", "--direction", "both",
                              "--base-amplitude", "0.035e-3,0.075e-3", "--freq", "5:100:40:log"],
     dict(levels=[0.035e-3, 0.075e-3], freq=wri.grid(5, 100, 40, log=True), solver="hbm", harmonics=9,
          direction="both")),
    ("thesis-bilinear.json", ["--solver", "ruzicka", "--base-amplitude", "0.035e-3,0.075e-3",
                              "--freq", "5:100:80:log"],
     dict(levels=[0.035e-3, 0.075e-3], freq=wri.grid(5, 100, 80, log=True), solver="ruzicka")),
    ("thesis-bilinear.json", ["--solver", "all", "--harmonics", "5", "--base-amplitude", "0.075e-3",
                              "--freq", "5:100:30:log"],
     dict(levels=[0.075e-3], freq=wri.grid(5, 100, 30, log=True), solver="all", harmonics=5)),
    ("typeB-masing23.json", ["--base-amplitude", "0.3e-3", "--z-max", "2e-4", "--freq", "5:100:50:log"],
     dict(levels=[0.3e-3], freq=wri.grid(5, 100, 50, log=True), z_max=2e-4)),
    ("typeB-table.json", ["--base-amplitude", "0.1e-3", "--freq", "5:100:40:log"],
     dict(levels=[0.1e-3], freq=wri.grid(5, 100, 40, log=True))),
]

COLUMNS = {"level": "level", "frequency_hz": "frequency", "branch": "branch", "z_amplitude_m": "z",
           "transmissibility": "transmissibility", "phase_deg": "phase", "storage_N_per_m": "storage",
           "loss_factor": "loss_factor", "iterations": "iterations", "peak_accel_ratio": "peak_accel_ratio"}


def cell(v):
    """A number as the CSV prints it ({:.10g}, empty when not finite, no -0)."""
    v = float(v)
    if not math.isfinite(v):
        return ""
    return format(0.0 if v == 0.0 else v, ".10g")


@pytest.fixture(params=range(len(CASES_CLI)), ids=[" ".join(c[1][:2]) + " " + c[0] for c in CASES_CLI])
def case(request, tmp_path):
    name, args, kw = CASES_CLI[request.param]
    out = tmp_path / "cli.csv"
    p = run_wri("sweep", CASES / name, *args, "--out", out, "--summary", "--quiet")
    res = wri.sweep(wri.load(CASES / name), csv=True, **kw)
    return out.read_text(), p.stdout, res


def test_csv_bytes_equal(case):
    text, _, res = case
    assert res.csv == text


def test_every_number_to_the_last_printed_digit(case):
    text, _, res = case
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(res)
    for col, attr in COLUMNS.items():
        if col not in rows[0]:
            continue
        got = getattr(res, attr)
        for i, row in enumerate(rows):
            want = row[col]
            if attr in ("branch", "iterations"):
                assert str(int(got[i])) == want, (col, i)
            else:
                assert cell(got[i]) == want, (col, i)
    for i, row in enumerate(rows):
        assert row["converged"] == ("true" if res.converged[i] else "false")
        assert row["stable"] == ("true" if res.stable[i] else "false")
        assert row["solver"] == res.solver[i]
        assert row["excitation"] == res.excitation


def test_statuses_round_trip(case):
    text, _, res = case
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [r["status"] for r in rows] == res.status
    for r, s, b, c, st, t in zip(rows, res.row_status, res.branch, res.converged, res.stable, res.transmissibility):
        assert s is wri.RowStatus(s.value)
        if s is wri.RowStatus.NO_SOLUTION:
            assert b == -1 and not c and math.isnan(t) and r["transmissibility"] == ""
        elif s is wri.RowStatus.NOT_CONVERGED:
            assert not c
        else:
            assert c and math.isfinite(t) and st == (s is wri.RowStatus.STABLE)


def test_summary_equals_cli(case):
    _, summary, res = case
    assert res.summary == summary
    assert len(res.reports) >= 1
    for r in res.reports:
        assert r["solved"] <= r["frequencies"]
        if r["peak_hz"] is not None:
            assert r["peak_value"] > 0


def test_solution_status_names_round_trip():
    words = {"converged", "not_converged", "oscillating", "diverged", "iteration_limit", "model_failed"}
    names = {wri.solution_status_name(s) for s in wri.SolutionStatus.__members__.values()}
    assert names == words
    for n, s in wri.SolutionStatus.__members__.items():
        assert wri.solution_status_name(s) == n.lower()
        assert wri.SolutionStatus(int(s)) == s
    for n, s in wri.PointStatus.__members__.items():
        assert wri.point_status_name(s) == n.lower()


def test_dict_system_equals_file_system():
    import json
    d = json.loads((CASES / "typeB-masing23.json").read_text())
    f = wri.grid(5, 100, 60, log=True)
    a = wri.sweep(wri.load(CASES / "typeB-masing23.json"), [0.075e-3], f, csv=True)
    b = wri.sweep(d, [0.075e-3], f, csv=True)
    assert a.csv == b.csv


def test_describe_equals_cli():
    p = run_wri("describe", CASES / "typeB-masing23.json", "--amplitude", "1e-6:1e-2:9")
    rows = list(csv.DictReader(io.StringIO(p.stdout)))
    z = np.array([float(r["amplitude_m"]) for r in rows])
    d = wri.describe(CASES / "typeB-masing23.json", z)
    for i, r in enumerate(rows):
        for col, key in (("storage_N_per_m", "storage"), ("loss_N_per_m", "loss"), ("loss_factor", "loss_factor")):
            assert format(float(d[key][i]), ".9g") == r[col], (col, i)
        assert d["range"][i] == r["range"]


def test_single_frequency_solve_is_the_sweep():
    s = wri.load(CASES / "typeB-masing23.json")
    f = wri.grid(5, 100, 30, log=True)
    res = wri.sweep(s, [0.075e-3], f)
    solver = wri.Solver(s)
    for i, fi in enumerate(f):
        p = solver.solve(fi, 0.075e-3)
        assert p["status"] == wri.PointStatus.OK
        zs = [x["z"] for x in p["solutions"]]
        rows = np.flatnonzero(res.frequency == fi)
        assert np.array_equal(res.z[rows], np.array(zs))
        for x in p["solutions"]:
            assert x["status"] == wri.SolutionStatus.CONVERGED and x["residual"] <= 1e-10
    t, st = solver.peak_transmissibility(f, 0.075e-3)
    assert np.all(np.isfinite(t)) and np.all(st == int(wri.PointStatus.OK))
