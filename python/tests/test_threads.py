"""Threads give identical results: wri's own threads (threads=N) and Python threads
(concurrent.futures) running sweeps and single-frequency solves at the same time."""
import concurrent.futures as cf

import numpy as np

import wri
from conftest import CASES, SOURCE

F = wri.grid(5, 100, 200, log=True)
LEVELS = [0.035e-3, 0.075e-3, 0.3e-3]


def same(a, b):
    assert a.csv == b.csv
    for k in wri.SweepResult._ARRAYS:
        assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k
    assert a.status == b.status and a.summary == b.summary


def test_threads_argument_gives_the_serial_result():
    s = wri.load(CASES / "typeB-masing23.json")
    one = wri.sweep(s, LEVELS, F, csv=True)
    same(one, wri.sweep(s, LEVELS, F, threads=2, csv=True))
    b = wri.load(CASES / "thesis-bilinear.json")
    one = wri.sweep(b, LEVELS[:2], F[::4], solver="hbm", harmonics=7, csv=True)
    same(one, wri.sweep(b, LEVELS[:2], F[::4], solver="hbm", harmonics=7, threads=2, csv=True))


def test_python_threads_give_identical_sweeps():
    s = wri.load(CASES / "typeB-masing23.json")
    serial = [wri.sweep(s, [y], F, csv=True) for y in LEVELS * 2]
    with cf.ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(lambda y: wri.sweep(s, [y], F, csv=True), LEVELS * 2))
    for a, b in zip(serial, parallel):
        same(a, b)


def test_python_threads_share_one_solver():
    solver = wri.Solver(CASES / "typeB-masing23.json")
    serial = [solver.peak_transmissibility(F, y) for y in LEVELS * 2]
    with cf.ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(lambda y: solver.peak_transmissibility(F, y), LEVELS * 2))
    for (ta, sa), (tb, sb) in zip(serial, parallel):
        assert np.array_equal(ta, tb, equal_nan=True) and np.array_equal(sa, sb)


def test_python_threads_give_identical_body_sweeps():
    body = wri.body(CASES / "canister.json")
    f = wri.grid(12, 40, 7, log=True)
    levels = [2.0, 5.0, 8.0]
    serial = [wri.sweep_body(body, [a], f, kind="base_acceleration", csv=True) for a in levels * 2]
    with cf.ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(lambda a: wri.sweep_body(body, [a], f, kind="base_acceleration", csv=True),
                               levels * 2))
    for a, b in zip(serial, parallel):
        same(a, b)
        assert a.output == b.output


def test_python_threads_give_identical_shocks_and_random_responses():
    body = wri.body(CASES / "canister.json")
    pulses = ["half-sine:10g:11ms", "haversine:20g:6ms", "sawtooth:15g:8ms"]
    serial = [wri.shock(body, p, duration=0.06).summary_json() for p in pulses]
    with cf.ThreadPoolExecutor(max_workers=3) as ex:
        parallel = list(ex.map(lambda p: wri.shock(body, p, duration=0.06).summary_json(), pulses))
    assert serial == parallel
    psds = ["10:0.001,100:0.001", "10:0.004,100:0.004"]
    serial = [wri.random_body(body, p).psd_csv() for p in psds]
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        parallel = list(ex.map(lambda p: wri.random_body(body, p).psd_csv(), psds))
    assert serial == parallel


def test_python_threads_give_identical_structure_sweeps_and_shocks():
    frame = wri.structure(SOURCE / "apps" / "examples" / "structure-frame" / "frame.json")  # one reduction, shared
    f = wri.grid(5, 40, 6)
    levels = [1.0, 3.0]
    args = dict(kind="base_acceleration", outputs=["dof:mid_z", "mount:A1.tc"], csv=True)
    serial = [wri.sweep_structure(frame, [a], f, **args) for a in levels * 2]
    with cf.ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(lambda a: wri.sweep_structure(frame, [a], f, **args), levels * 2))
    for a, b in zip(serial, parallel):
        same(a, b)
        assert a.output == b.output
    shock = wri.structure(SOURCE / "apps" / "examples" / "structure-frame" / "frame-shock.json")
    pulses = ["half-sine:10g:11ms", "haversine:20g:6ms"]
    run = lambda p: wri.shock(shock, p, duration=0.03, srs_max=500.0, srs_per_octave=3).summary_json()  # noqa: E731
    serial = [run(p) for p in pulses]
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        assert list(ex.map(run, pulses)) == serial
