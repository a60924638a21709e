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
