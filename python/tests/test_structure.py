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
from conftest import CASES, SOURCE, run_wri
from test_body import check_arrays_equal_csv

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


def two_masses(folder):
    """Two unit point masses (x, y, z each) joined by springs 1e6, 2e6, 3e6 N/m, one mount at the
    first: along z the two-degree-of-freedom system base - k_e - m - k_z - m."""
    K = np.zeros((6, 6))
    for c, k in enumerate((1e6, 2e6, 3e6)):
        K[c, c] = K[c + 3, c + 3] = k
        K[c, c + 3] = K[c + 3, c] = -k
    for name, A in (("K.mtx", K), ("M.mtx", np.eye(6))):
        entries = [(i + 1, j + 1, A[i, j]) for j in range(6) for i in range(j, 6) if A[i, j] != 0]
        (folder / name).write_text("%%MatrixMarket matrix coordinate real symmetric\n6 6 {}\n".format(len(entries))
                                   + "".join("{} {} {!r}\n".format(*e) for e in entries))
    spec = {"structure": {"stiffness": "K.mtx", "mass": "M.mtx", "cutoff_hz": 100},
            "mounts": [{"name": "A", "dofs": [0, 1, 2], "axes": {"tc": [0, 0, 1], "shear": [1, 0, 0]},
                        "tc": BILINEAR, "shear": BILINEAR, "roll": BILINEAR}],
            "outputs": {"near_z": 2, "far_z": 5}}
    return wri.structure(spec, name="two masses", base_dir=folder)


def test_structure_response_equals_the_two_degree_of_freedom_solution(tmp_path):
    s = two_masses(tmp_path)
    assert s.outputs == ["far_z", "near_z"] and s.attachment_dofs == [0, 1, 2] and s.axis_count == 3
    f = np.array([3.0, 11.0, 40.0, 150.0, 400.0])
    ke = 3e4 + 2e3j  # every axis
    kz, tol = 3e6, 1e-10
    r = wri.structure_response(s, f, axis_stiffness=[ke] * 3, base_amplitude=2e-3)
    w2 = (2 * np.pi * f) ** 2
    for i in range(len(f)):
        D = np.array([[ke + kz - w2[i], -kz], [-kz, kz - w2[i]]])
        near, far = np.linalg.solve(D, [ke * 2e-3, 0.0])
        assert abs(r["response"][i, 1] - near) <= tol * abs(near) and abs(r["response"][i, 0] - far) <= tol * abs(far)
        assert abs(r["attachments"][i, 2] - near) <= tol * abs(near)
        assert abs(r["attachments"][i, 0]) <= tol * abs(near)  # nothing moves along x
    # a force at the far mass with the base at rest; base acceleration A is displacement -A / w^2
    g = wri.structure_response(s, f, axis_stiffness=[ke] * 3, base_amplitude=0.0, loads={5: 1.5})
    a = wri.structure_response(s, f, axis_stiffness=[ke] * 3, base_input="acceleration", base_amplitude=1.0)
    for i in range(len(f)):
        D = np.array([[ke + kz - w2[i], -kz], [-kz, kz - w2[i]]])
        near, far = np.linalg.solve(D, [0.0, 1.5])
        assert abs(g["response"][i, 0] - far) <= tol * abs(far)
        near, far = np.linalg.solve(D, [-ke / w2[i], 0.0])
        assert abs(a["response"][i, 0] - far) <= tol * abs(far)


def test_structure_response_reduced_equals_full_and_moves_rigidly_at_low_frequency(tmp_path):
    f = wri.grid(1, 300, 25, log=True)
    # cutoff 300 Hz: the fixed-interface modes and residual vectors span the whole model, so the
    # reduction is exact; cutoff 60 Hz: Craig-Bampton's approximation, close well below the cutoff
    for cutoff, below, tol in ((300.0, 300.0, 1e-9), (60.0, 15.0, 1e-5)):
        folder = tmp_path / str(cutoff)
        folder.mkdir()
        path, _ = write_structure(folder, cutoff_hz=cutoff)
        s = wri.structure(path)
        for direction in ((1, 0, 0), (0, 1, 1)):
            red = wri.structure_response(s, f, state="slipping", base_direction=direction, base_amplitude=1e-3)
            full = wri.structure_response(s, f, state="slipping", base_direction=direction, base_amplitude=1e-3,
                                          full=True)
            scale = np.abs(full["response"]).max(axis=1)
            err = np.abs(red["response"] - full["response"]).max(axis=1) / scale
            assert np.all(err[f <= below] <= tol), (cutoff, err)
    # the state's stiffness with the structural loss (none here) is the default axis stiffness
    k = s.axis_stiffness("stuck")
    a = wri.structure_response(s, f, "stuck", loads=[(4, 2.0)], base_amplitude=0.0)
    b = wri.structure_response(s, f, axis_stiffness=k, loads=[(4, 2.0)], base_amplitude=0.0)
    assert np.array_equal(a["response"], b["response"])
    # far below the first mode the structure follows the base rigidly
    low = wri.structure_response(s, [1e-3], axis_stiffness=k * (1 + 0.05j), base_direction=(1, 0, 0))
    assert np.allclose(low["response"][0], [1.0, 0.0], atol=1e-6)  # end_x, mid_z


def test_bad_structure_response_input_raises_value_error(tmp_path):
    s = two_masses(tmp_path)
    with pytest.raises(ValueError, match="axis_stiffness: 2 values given for the 3 mount axes"):
        wri.structure_response(s, [10.0], axis_stiffness=[1e4, 1e4])
    with pytest.raises(ValueError, match="loads: DOF 6 is outside the structure's 6 DOFs"):
        wri.structure_response(s, [10.0], loads={6: 1.0})
    with pytest.raises(ValueError, match="base_input: 'velocity' is not displacement or acceleration"):
        wri.structure_response(s, [10.0], base_input="velocity")
    with pytest.raises(ValueError, match="freq: frequencies must be finite and > 0"):
        wri.structure_response(s, [0.0])


# --- the nonlinear sweeps and the shock of `wri sweep` / `wri shock` on a structure file ---

FRAME = SOURCE / "apps" / "examples" / "structure-frame"
FRAME_GRID = "5:40:8"


@pytest.mark.parametrize("solver,extra", [("iterative", {}), ("hbm", {"harmonics": 3})])
def test_sweep_structure_equals_the_cli_csv_and_summary(tmp_path, solver, extra):
    frame = str(FRAME / "frame.json")
    outputs = ["dof:mid_z", "mount:A1.tc"]
    out = tmp_path / "frame.csv"
    args = ["sweep", frame, "--base-accel", 3, "--freq", FRAME_GRID, "--solver", solver, "--base-direction", "1,0,1",
            "--output", outputs[0], "--output", outputs[1], "--out", out, "--summary", "--quiet"]
    if "harmonics" in extra:
        args += ["--harmonics", extra["harmonics"]]
    p = run_wri(*args)
    s = wri.structure(frame)
    r = wri.sweep_structure(s, [3.0], wri.grid(5, 40, 8), kind="base_acceleration", solver=solver, outputs=outputs,
                            base_direction=[1, 0, 1], csv=True, **extra)
    text = out.read_text()
    assert r.csv == text
    assert r.summary == p.stdout
    check_arrays_equal_csv(r, text)  # the arrays are what the CSV prints
    assert set(r.output) == set(outputs) and r.converged_count > 0


def test_sweep_structure_from_the_file_a_dict_and_the_default_outputs(tmp_path):
    path, spec = write_structure(tmp_path)
    a = wri.sweep_structure(path, [1e-3], [20.0, 40.0], csv=True)
    b = wri.sweep_structure(wri.structure(spec, base_dir=tmp_path), [1e-3], [20.0, 40.0], csv=True)
    assert a.csv == b.csv
    # every named DOF (in the structure's order), then every mount's three axes, per grid point
    labels = ["dof:" + n for n in wri.structure(path).outputs] + ["mount:{}.{}".format(m, x) for m in "AB" for x in ("tc", "shear", "roll")]
    assert a.output[:len(labels)] == labels


def test_bad_sweep_structure_input_raises_the_cli_message(tmp_path):
    path, _ = write_structure(tmp_path)
    s = wri.structure(path)
    with pytest.raises(ValueError, match=r"harmonics: applies to solver='hbm' \(harmonic balance\), not to "
                                         r"solver='iterative'"):
        wri.sweep_structure(s, [1e-3], [20.0], harmonics=3)
    with pytest.raises(ValueError, match="max_iterations: steers the iterative method on a structure"):
        wri.sweep_structure(s, [1e-3], [20.0], solver="hbm", max_iterations=10)
    with pytest.raises(ValueError, match="outputs: output 'dof:tip'"):
        wri.sweep_structure(s, [1e-3], [20.0], outputs=["dof:tip"])
    with pytest.raises(ValueError, match="solver: 'ruzicka' on a flexible structure"):
        wri.sweep_structure(s, [1e-3], [20.0], solver="ruzicka")
    with pytest.raises(ValueError, match="kind: a force on a flexible structure needs the DOF it acts at"):
        wri.sweep_structure(s, [1.0], [20.0], kind="force")
    with pytest.raises(ValueError, match="base_direction: a direction of zero length"):
        wri.sweep_structure(s, [1e-3], [20.0], base_direction=[0, 0, 0])


SHOCK_ARGS = dict(duration=0.015, srs_max=500.0, srs_per_octave=3)  # just past the 11 ms pulse


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_structure_shock_equals_the_cli_files(tmp_path, model):
    frame = str(FRAME / "frame-shock.json")
    out = tmp_path / "shock"
    run_wri("shock", frame, "--pulse", "half-sine:20g:11ms", "--duration", SHOCK_ARGS["duration"], "--srs-max",
            SHOCK_ARGS["srs_max"], "--srs-per-octave", SHOCK_ARGS["srs_per_octave"], "--base-direction", "1,0,2",
            "--outputs", "dof:mid_z,mount:A1.tc", "--model", model, "--out", out)
    r = wri.shock(frame, "half-sine:20g:11ms", base_direction=[1, 0, 2], outputs=["dof:mid_z", "mount:A1.tc"],
                  model=model, **SHOCK_ARGS)
    assert isinstance(r, wri.StructureShockResult) and r.ok
    assert r.time_csv() == (out / "time.csv").read_text()
    assert r.srs_csv() == (out / "srs.csv").read_text()
    assert r.summary_json() == (out / "summary.json").read_text()
    assert r.outputs == ["dof:mid_z", "mount:A1.tc"]
    assert r.summary["energy"]["elastic_J"] == r.energy["elastic_J"]
    assert set(r.srs) == {"input", "dof:mid_z"}


def test_structure_shock_from_a_structure_and_by_default_outputs():
    s = wri.structure(FRAME / "frame-shock.json")
    r = wri.shock(s, "half-sine:20g:11ms", **SHOCK_ARGS)
    assert r.outputs == ["dof:" + n for n in s.outputs] + [
        "mount:A{}.{}".format(i, x) for i in range(1, 5) for x in ("tc", "shear", "roll")]
    # the energy balance closes (input = kinetic + elastic + viscous + mount work)
    assert r.energy["balance_relative_error"] < 1e-6


def test_bad_structure_shock_input_raises_the_cli_message(tmp_path):
    frame = str(FRAME / "frame.json")  # a structural loss factor of 0.02: no time-domain law
    with pytest.raises(ValueError) as e:
        wri.shock(frame, "half-sine:20g:11ms", **SHOCK_ARGS)
    p = run_wri("shock", frame, "--pulse", "half-sine:20g:11ms", "--duration", SHOCK_ARGS["duration"], "--srs-max",
                SHOCK_ARGS["srs_max"], "--out", tmp_path / "x", check=False)
    assert p.returncode != 0 and str(e.value) in p.stderr
    with pytest.raises(ValueError, match="model coarse: expected reduced or full"):
        wri.shock(FRAME / "frame-shock.json", "half-sine:20g:11ms", model="coarse", **SHOCK_ARGS)
    with pytest.raises(ValueError, match=r"frame-shock.json: .*'dof:tip'"):
        wri.shock(FRAME / "frame-shock.json", "half-sine:20g:11ms", outputs=["dof:tip"], **SHOCK_ARGS)
    body = CASES / "canister.json"
    with pytest.raises(ValueError, match="model full: applies to a flexible structure only; .* is not one"):
        wri.shock(body, "half-sine:20g:11ms", model="full", **SHOCK_ARGS)


def test_structure_sweep_and_shock_release_the_gil():
    from conftest import ran_during
    frame = wri.structure(FRAME / "frame.json")
    assert len(ran_during(lambda: wri.sweep_structure(frame, [1.0, 3.0], wri.grid(5, 40, 30),
                                                      kind="base_acceleration"))) > 0
    shock = wri.structure(FRAME / "frame-shock.json")
    assert len(ran_during(lambda: wri.shock(shock, "half-sine:20g:11ms", duration=0.2, srs_max=500.0))) > 0
