"""Shared helpers: the source tree, the wri binary (WRI_BINARY, set by CTest) and running it."""
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("WRI_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CASES = SOURCE / "validation" / "cases"


def wri_binary():
    b = os.environ.get("WRI_BINARY")
    if not b or not os.path.exists(b):
        pytest.skip("WRI_BINARY is not set to the built wri program (ctest sets it)")
    return b


def run_wri(*args, check=True):
    p = subprocess.run([wri_binary(), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError("wri {} failed ({}): {}".format(" ".join(map(str, args)), p.returncode, p.stderr))
    return p


def ran_during(call):
    """Runs call() in another thread while this thread runs Python, and returns the times this thread
    ran in the middle third of the call. Were the GIL held through the call (C++ that calls no
    Python), this thread could not run a single Python line between its start and end; released, it
    runs throughout. Robust to load: the OS deschedules a runnable thread for milliseconds, not for a
    third of the call."""
    import threading
    import time
    window = {}
    done = threading.Event()

    def work():
        try:
            window["start"] = time.perf_counter()
            call()
            window["end"] = time.perf_counter()
        finally:
            done.set()

    ticks = []
    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
    t.join()
    start, end = window["start"], window["end"]
    third = (end - start) / 3
    return [x for x in ticks if start + third < x < end - third]
