"""wri.structure_modes (and wri.modes on a structure file) equal `wri modes STRUCTURE.json` to the
CSV's last printed digit, from the file or a dict, with the Craig-Bampton reduction's sizes; bad
input raises ValueError with the command line's message."""
import csv
import io
import json
import math

import numpy as np
import pytest

import wri
from conftest import run_wri

NODES = 6  # a chain of point masses along x, three translations each
BILINEAR = {"model": "bilinear", "k_inf": 1e4, "k": 2e4, "slip_force": 1.0}


def write_structure(folder, cutoff_hz=60.0):
    """K and M of a chain of NODES point masses (1 kg each, 0.5 kg at the ends) joined by springs of
    1e6, 2e6, 3e6 N/m in x, y, z; mounts at both end nodes; the system file. Returns its path."""
    n = 3 * NODES
    K = np.zeros((n, n))
    for i in range(NODES - 1):
        for c, k in enumerate((1e6, 2e6, 3e6)):
            a, b = 3 * i + c, 3 * (i + 1) + c
            K[a, a] += k
            K[b, b] += k
            K[a, b] -= k
            K[b, a] -= k
    m = np.ones(n)
    m[:3] = m[-3:] = 0.5

    def mtx(path, A):
        entries = [(i, j, A[i, j]) for j in range(n) for i in range(j, n) if A[i, j] != 0.0]
        lines = ["%%MatrixMarket matrix coordinate real symmetric", "{} {} {}".format(n, n, len(entries))]
        lines += ["{} {} {!r}".format(i + 1, j + 1, v) for i, j, v in entries]
        path.write_text("\n".join(lines) + "\n")

    mtx(folder / "K.mtx", K)
    mtx(folder / "M.mtx", np.diag(m))
    last = 3 * (NODES - 1)
    spec = {"name": "chain", "structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": cutoff_hz},
            "mounts": [
                {"name": "A", "dofs": [0, 1, 2], "axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
                 "tc": BILINEAR, "shear": BILINEAR, "roll": BILINEAR},
                {"name": "B", "dofs": [last, last + 1, last + 2], "axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
                 "tc": dict(BILINEAR, k=4e4), "shear": BILINEAR, "roll": BILINEAR}],
            "outputs": {"mid_z": 3 * (NODES // 2) + 2, "end_x": last}}
    path = folder / "chain.json"
    path.write_text(json.dumps(spec))
    return path, spec


def g9(v):
    return "{:.9g}".format(v)


@pytest.mark.parametrize("state", ["stuck", "slipping"])
def test_structure_modes_equal_the_cli(tmp_path, state):
    path, spec = write_structure(tmp_path)
    p = run_wri("modes", path, "--state", state)
    rows = list(csv.DictReader(io.StringIO(p.stdout)))
    s = wri.structure_modes(path, state)
    assert isinstance(s, wri.StructureModes) and s.state == state
    assert len(s) == len(rows) and s.outputs == ["end_x", "mid_z"]
    for i, row in enumerate(rows):
        assert row["frequency_hz"] == g9(s.frequency[i])
        for j, axis in enumerate("xyz"):
            v = s.mass_fraction[i, j]
            assert row["mass_fraction_" + axis] == ("" if math.isnan(v) else g9(0.0 if abs(v) < 1e-12 else v))
        for j, name in enumerate(s.outputs):
            assert row["phi_" + name] == g9(s.output_shapes[i, j])
    assert np.allclose(s.mass_fraction.sum(axis=0), 1.0, atol=1e-9)  # the mass fractions sum to 1
    red = s.reduction
    assert red["dofs"] == 3 * NODES and red["boundary_dofs"] == 6
    assert red["reduced_size"] == 6 + red["fixed_interface_modes"] + red["residual_vectors"] == len(s)
    assert np.all(red["fixed_interface_hz"] < 60.0)
    # wri.modes dispatches on the file, as wri modes does; a dict gives the same modes
    assert np.array_equal(wri.modes(path, state).frequency, s.frequency)
    d = wri.structure_modes(spec, state, name="chain dict", base_dir=tmp_path)
    assert np.array_equal(d.frequency, s.frequency) and d.source == "chain dict"


def test_structure_axis_stiffness_is_the_state_limit(tmp_path):
    path, _ = write_structure(tmp_path)
    stuck, slipping = wri.structure_modes(path, "stuck"), wri.structure_modes(path, "slipping")
    # bilinear: stuck k_inf + k, slipping k_inf; mount B's tc axis k = 4e4
    assert stuck.axis_stiffness.tolist() == [3e4, 3e4, 3e4, 5e4, 3e4, 3e4]
    assert slipping.axis_stiffness.tolist() == [1e4] * 6
    assert np.all(slipping.frequency <= stuck.frequency * (1 + 1e-12))


def test_bad_structure_input_raises_the_cli_message(tmp_path):
    path, spec = write_structure(tmp_path)
    spec["mounts"][1]["dofs"] = [0, 1, 99]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(spec))
    p = run_wri("modes", bad, check=False)
    assert p.returncode != 0
    with pytest.raises(ValueError) as e:
        wri.structure_modes(bad)
    assert str(e.value) in p.stderr
    with pytest.raises(ValueError, match="state: 'loose' is not stuck or slipping"):
        wri.structure_modes(path, "loose")
