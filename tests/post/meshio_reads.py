#!/usr/bin/env python3
"""meshio reads what `shiprk post` writes: one .vtu of the series (points, fields, TimeValue,
the component name table) and the XDMF index of the results file (meshio's TimeSeriesReader:
the time steps, times and fields of /frames in results.h5).

Usage: meshio_reads.py SHIPRK_BINARY SCENE.yaml
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import meshio
import numpy as np


def run(*args):
    done = subprocess.run(list(args), capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {done.returncode}\n{done.stdout}\n{done.stderr}")


def check(condition, what):
    if not condition:
        sys.exit("FAILED: " + what)


def main():
    shiprk, scene = sys.argv[1], sys.argv[2]
    out = tempfile.mkdtemp(prefix="shiprk_meshio_")
    run(shiprk, "run", scene, "-o", out, "-j", "1", "-q")
    results = os.path.join(out, "results.h5")
    post = os.path.join(out, "post")
    run(shiprk, "post", results, "-o", post)

    with h5py.File(results, "r") as f:  # HDF5 finds the superblock behind the shiprk header
        frames = sorted(f["frames"].keys())
        times = [float(f["frames"][k].attrs["time"]) for k in frames]
        position = f["model/particles/position"][()]
        names = [n.decode() if isinstance(n, bytes) else n for n in f["model/components/name"][()]]
        last_u = f["frames"][frames[-1]]["displacement"][()]
        last_mises = f["frames"][frames[-1]]["mises_max"][()]
        cells = len(f["model/cells/component"])
    check(len(frames) >= 3, f"the run wrote {len(frames)} frames, expected at least 3")

    # One .vtu: deformed points, fields under their unit-suffixed names, time and name table.
    shell = meshio.read(os.path.join(post, "results_vtk", f"shell_{len(frames) - 1:06d}.vtu"))
    check(np.allclose(shell.points, position + last_u, rtol=0, atol=1e-12),
          "shell points are not X + u of the last frame")
    check(shell.point_data["displacement_m"].shape == position.shape, "displacement_m shape")
    mises = np.concatenate([b for b in shell.cell_data["mises_max_Pa"]])
    check(np.allclose(mises, last_mises), "mises_max_Pa differs from /frames/.../mises_max")
    check(math.isclose(float(shell.field_data["TimeValue"][0]), times[-1], rel_tol=1e-15),
          f"TimeValue {shell.field_data['TimeValue']} is not the frame time {times[-1]}")
    table = shell.field_data["component_names"]
    read_names = [bytes(row).rstrip(b"\0").decode() for row in np.atleast_2d(table)]
    check(read_names == names, f"component_names {read_names}, expected {names}")

    # The XDMF: every frame of the results file, in order, with its time and fields.
    xdmf = os.path.join(post, "results.xdmf")
    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        points, blocks = reader.read_points_cells()
        check(np.array_equal(points, position), "XDMF points are not the reference positions")
        check(sum(len(b.data) for b in blocks) == cells, "XDMF cell count")
        check(reader.num_steps == len(frames),
              f"XDMF has {reader.num_steps} time steps, the results file {len(frames)}")
        for k in range(reader.num_steps):
            t, point_data, cell_data = reader.read_data(k)
            check(t == times[k], f"step {k}: time {t}, expected {times[k]}")
        check(np.array_equal(point_data["displacement_m"], last_u), "last step's displacement_m")
        got = np.concatenate([b for b in cell_data["mises_max_Pa"]])
        check(np.array_equal(got, last_mises), "last step's mises_max_Pa")
    print(f"meshio: {len(frames)} frames, {cells} cells, components {names}: ok")
    shutil.rmtree(out)  # kept when a check fails, to look at


if __name__ == "__main__":
    main()
