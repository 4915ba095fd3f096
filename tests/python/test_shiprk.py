#!/usr/bin/env python3
"""The Python module `shiprk` (docs/python.md) against the `shiprk` command.

Usage: test_shiprk.py SHIPRK_BINARY SOURCE_DIR [TEST ...]   (PYTHONPATH holds build/python)
Each test_* function runs in a fresh folder of its own; a failed assert fails the script.
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

import shiprk

BINARY, SOURCE = sys.argv[1], sys.argv[2]
PLATE = os.path.join(SOURCE, "tests", "scenes", "cli_small_plate.yaml")


def test_import():
    assert re.fullmatch(r"\d+\.\d+\.\d+", shiprk.__version__), shiprk.__version__
    assert issubclass(shiprk.Error, RuntimeError)
    for name in ("Scene", "read_scene", "mesh", "run", "read_results", "read_model", "post"):
        assert hasattr(shiprk, name), name


def test_scene_error_names_file_and_line():
    path = os.path.join(SOURCE, "tests", "scenes", "error_unknown_key.yaml")
    try:
        shiprk.Scene.load(path)
    except shiprk.Error as e:
        msg = str(e)
    else:
        raise AssertionError("no error for " + path)
    # the library's own message: FILE:LINE: key: what is wrong, what is expected
    assert re.search(r"error_unknown_key\.yaml:8: geometry\.plate\.thicknes: unknown key, did you mean "
                     r"'thickness'", msg), msg
    try:
        shiprk.read_scene("no-such-scene.yaml")
    except shiprk.Error as e:
        assert "no-such-scene.yaml: no such file" in str(e), str(e)
    else:
        raise AssertionError("no error for a missing scene")


def test_mesh_run_read_results_match_the_command():
    scene = shiprk.Scene.load(PLATE)
    assert scene.title == "CLI test plate" and scene.end_time == 3e-4
    model = shiprk.mesh(scene)
    n, m = model.num_particles, model.num_cells
    assert model.particles.shape == (n, 3) and n > 50
    assert model.cells.shape == (m, 4) and m > 0
    assert model.cells.max() < n and model.cells.min() >= -1
    assert model.component_names == ["plate"]
    assert abs(model.area.sum() - 0.254 ** 2) < 1e-9, model.area.sum()
    assert len(model.component_particles("plate")) == n
    assert "plate.edges" in model.particle_sets

    lines = []
    run = shiprk.run(scene, model, "out", progress=lines.append)
    assert run["status"] == "complete" and run["steps"] > 0, run
    assert any(line.startswith("done:") for line in lines), lines
    assert os.path.exists("out/results.h5") and os.path.exists("out/scene.yaml")

    res = shiprk.read_results(run["results"])
    f = len(res.times)
    assert f == 4, res.times  # 0 .. 3e-4 every 1e-4
    assert abs(res.times[-1] - 3e-4) < 1e-12
    assert res.displacement.shape == (f, n, 3)
    assert res.velocity.shape == (f, n, 3)
    assert res.plastic_strain.shape == (f, m)
    assert res.particle_plastic_strain.shape == (f, n)
    assert res.model.particles.shape == (n, 3)
    e = res.energies
    assert len(e["time"]) == len(e["kinetic"]) == len(e["external_work"]) > 10
    assert e["external_work"][-1] > 0
    g = res.gauges["centre"]
    assert g["displacement"].shape == (len(g["time"]), 3)

    info = json.loads(subprocess.run([BINARY, "info", run["results"], "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    peak = np.linalg.norm(res.displacement, axis=2).max()
    assert peak > 1e-4, peak  # 2 MPa on a 6 mm plate moves it
    assert abs(peak - info["peak"]["displacement_m"]) <= 1e-12 * peak, (peak, info["peak"])
    assert info["frame_times_s"] == list(res.times)
    gauge_peak = np.linalg.norm(g["displacement"], axis=1).max()
    assert abs(gauge_peak - info["gauges"][0]["peak_displacement_m"]) <= 1e-12 * gauge_peak
    assert abs(np.nanmax(res.plastic_strain) - info["peak"]["plastic_strain"]) <= 1e-12

    summary = shiprk.post(run["results"], "post", vtk=False, pictures=False,
                          damage_threshold=1e-4)
    assert isinstance(summary["damage"], list) and isinstance(summary["holes"], list)
    assert summary["damage"], "a plastic plate has a damage region at threshold 1e-4"
    d = summary["damage"][0]
    assert d["area"] > 0 and d["particles"] > 0 and d["components"] == ["plate"], d
    assert d["peak_plastic_strain"] > 1e-4
    assert summary["summary"]["damage"][0]["area_m2"] == d["area"], summary["summary"]["damage"]


def test_progress_exception_stops_the_run():
    scene = shiprk.Scene.load(PLATE)
    model = shiprk.mesh(scene)

    class Stop(Exception):
        pass

    def progress(line):
        raise Stop(line)

    try:
        shiprk.run(scene, model, "out", progress=progress)
    except Stop:
        pass
    else:
        raise AssertionError("the callback's exception did not reach the caller")
    assert not os.path.exists("out/results.h5")


def test_standoff_sweep_coarse():
    script = os.path.join(SOURCE, "ship-models", "cabin", "standoff_sweep.py")
    subprocess.run([sys.executable, script, "--spacing", "0.05", "--end-time", "1e-5",
                    "--standoffs", "0.2", "0.4", "-o", "sweep", "-q"], check=True)
    with open("sweep/standoff_sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0].keys()) == ["standoff_m", "charge_mass_kg", "shock_factor",
                                    "peak_deflection_m", "peak_plastic_strain", "torn_area_m2",
                                    "holes"], rows[0].keys()
    assert [float(r["standoff_m"]) for r in rows] == [0.4, 0.2]  # by rising shock factor
    for r in rows:
        assert abs(float(r["shock_factor"]) - 0.02 ** 0.5 / float(r["standoff_m"])) < 1e-12
    # the nearer charge pushes the shell further
    assert float(rows[1]["peak_deflection_m"]) > float(rows[0]["peak_deflection_m"]) > 0, rows
    with open("sweep/standoff_sweep.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def main():
    tests = [(k, v) for k, v in globals().items() if k.startswith("test_")]
    wanted = sys.argv[3:]
    unknown = set(wanted) - {name for name, _ in tests}
    assert not unknown, f"no such test: {sorted(unknown)}"
    top = os.getcwd()
    for name, fn in tests:
        if wanted and name not in wanted:
            continue
        work = tempfile.mkdtemp(prefix=name + "-")
        os.chdir(work)
        try:
            fn()
        finally:
            os.chdir(top)
        shutil.rmtree(work)
        print("ok", name, flush=True)


if __name__ == "__main__":
    main()
