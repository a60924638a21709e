"""The progress callback of sweep(): called with the GIL held, rate-limited, a final call with
done == total, and an exception raised in it stops the sweep and propagates (every solver, with
wri's threads too); the module works normally afterwards."""
import threading

import pytest

import wri
from conftest import CASES, SOURCE

F = wri.grid(5, 100, 120, log=True)
LEVELS = [0.035e-3, 0.075e-3]


class Stop(Exception):
    pass


@pytest.mark.parametrize("solver,threads,case", [("iterative", 1, "typeB-masing23.json"),
                                                 ("iterative", 2, "typeB-masing23.json"),
                                                 ("hbm", 2, "thesis-bilinear.json"),
                                                 ("ruzicka", 1, "thesis-bilinear.json"),
                                                 ("all", 2, "thesis-bilinear.json")])
def test_progress_reports_and_finishes(solver, threads, case):
    calls, holders = [], set()

    def progress(done, total):
        calls.append((done, total))
        holders.add(threading.get_ident())

    r = wri.sweep(CASES / case, LEVELS, F, solver=solver, threads=threads, progress=progress, progress_interval=0,
                  csv=True)
    total = len(LEVELS) * len(F)
    assert calls[-1] == (total, total)
    assert len(calls) >= 2
    assert all(0 <= d <= t for d, t in calls)
    # the same rows as without a callback
    assert r.csv == wri.sweep(CASES / case, LEVELS, F, solver=solver, threads=threads, csv=True).csv


@pytest.mark.parametrize("solver,threads,case", [("iterative", 1, "typeB-masing23.json"),
                                                 ("iterative", 2, "typeB-masing23.json"),
                                                 ("hbm", 2, "thesis-bilinear.json"),
                                                 ("ruzicka", 2, "thesis-bilinear.json")])
def test_an_exception_in_the_callback_stops_the_sweep(solver, threads, case):
    calls = []

    def progress(done, total):
        calls.append(done)
        raise Stop("stopped at {} of {}".format(done, total))

    with pytest.raises(Stop, match="stopped at"):
        wri.sweep(CASES / case, LEVELS, F, solver=solver, threads=threads, progress=progress, progress_interval=0)
    assert len(calls) == 1          # never called again once it raised
    r = wri.sweep(CASES / case, LEVELS, F, solver=solver, threads=threads)   # and nothing is left broken
    assert len(r) > 0


def test_progress_is_rate_limited():
    calls = []
    wri.sweep(CASES / "typeB-masing23.json", LEVELS, F, progress=lambda d, t: calls.append((d, t)),
              progress_interval=1e6)
    assert calls == [(len(LEVELS) * len(F),) * 2]


def test_bad_progress_arguments_raise():
    with pytest.raises(ValueError, match="progress: expected a callable"):
        wri.sweep(CASES / "typeB-masing23.json", LEVELS, F, progress="yes")
    with pytest.raises(ValueError, match="progress_interval"):
        wri.sweep(CASES / "typeB-masing23.json", LEVELS, F, progress=print, progress_interval=float("nan"))


@pytest.mark.parametrize("solver", ["iterative", "hbm"])
def test_body_sweep_progress_finishes_and_stops(solver):
    body = wri.body(CASES / "canister.json")
    f = wri.grid(14, 30, 40) if solver == "iterative" else wri.grid(14, 30, 6)
    args = dict(kind="base_acceleration", solver=solver, outputs=["cg.z"], csv=True)
    if solver == "hbm":
        args.update(harmonics=3, direction="both")  # a call after each level's pass each way
    calls = []
    r = wri.sweep_body(body, [3.0], f, progress=lambda d, t: calls.append((d, t)), progress_interval=0, **args)
    assert len(calls) >= 2 and calls[-1][0] == calls[-1][1] and all(0 <= d <= t for d, t in calls)
    assert r.csv == wri.sweep_body(body, [3.0], f, **args).csv

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        wri.sweep_body(body, [3.0, 6.0], f, progress=stop, progress_interval=0, **args)
    assert wri.sweep_body(body, [3.0], f, **args).csv == r.csv  # works normally afterwards


def test_random_body_progress_finishes_and_stops():
    body = wri.body(CASES / "canister.json")
    calls = []
    r = wri.random_body(body, "10:0.002,100:0.002", progress=lambda d, t: calls.append((d, t)), progress_interval=0)
    assert r.ok and calls and calls[-1][0] == calls[-1][1]

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        wri.random_body(body, "10:0.002,100:0.002", progress=stop, progress_interval=0)


@pytest.mark.parametrize("solver", ["iterative", "hbm"])
def test_structure_sweep_progress_finishes_and_stops(solver):
    frame = wri.structure(SOURCE / "apps" / "examples" / "structure-frame" / "frame.json")
    f = wri.grid(5, 40, 8) if solver == "iterative" else wri.grid(10, 30, 3)
    args = dict(kind="base_acceleration", solver=solver, outputs=["dof:mid_z"], csv=True)
    if solver == "hbm":
        args.update(harmonics=3, direction="both")
    calls = []
    r = wri.sweep_structure(frame, [3.0], f, progress=lambda d, t: calls.append((d, t)), progress_interval=0, **args)
    assert len(calls) >= 2 and calls[-1][0] == calls[-1][1] and all(0 <= d <= t for d, t in calls)
    assert r.csv == wri.sweep_structure(frame, [3.0], f, **args).csv

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        wri.sweep_structure(frame, [3.0, 6.0], f, progress=stop, progress_interval=0, **args)
    assert wri.sweep_structure(frame, [3.0], f, **args).csv == r.csv  # works normally afterwards
