#!/usr/bin/env python3
"""`mpirun -np N shiprk run SCENE` against the serial `shiprk run SCENE` (docs/parallel.md):
the results files must hold the same bits in every dataset and attribute but the run's wall
time. Usage: mpirun_cli.py SHIPRK MPIEXEC SCENE RANKS..."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SKIP = {"wall_seconds"}


def differences(a, b):
    out = []

    def attrs(name, x, y):
        for k, v in x.attrs.items():
            if k in SKIP:
                continue
            w = y.attrs.get(k)
            if w is None or not np.array_equal(np.asarray(v), np.asarray(w)):
                out.append(f"{name}@{k}")

    def visit(name, obj):
        other = b.get(name)
        if other is None:
            out.append(f"{name}: missing")
            return
        attrs(name, obj, other)
        if isinstance(obj, h5py.Dataset):
            x, y = obj[()], other[()]
            same = x.shape == y.shape and (
                x.tolist() == y.tolist() if x.dtype.kind == "O" else x.tobytes() == y.tobytes())
            if not same:
                out.append(f"{name}: data")

    attrs("/", a, b)
    a.visititems(visit)
    return out


def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=dict(os.environ, OMP_NUM_THREADS="1"))
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n" + open(log).read())


def main():
    shiprk, mpiexec, scene = sys.argv[1:4]
    ranks = [int(r) for r in sys.argv[4:]]
    with tempfile.TemporaryDirectory() as tmp:
        serial = os.path.join(tmp, "serial")
        run([shiprk, "run", scene, "-o", serial, "-j", "1", "-q"], os.path.join(tmp, "serial.log"))
        bad = 0
        for n in ranks:
            d = os.path.join(tmp, f"np{n}")
            run([mpiexec, "-np", str(n), "--oversubscribe", "--allow-run-as-root", shiprk, "run",
                 scene, "-o", d, "-j", "1", "-q"], d + ".log")
            with h5py.File(os.path.join(serial, "results.h5"), "r") as a, \
                    h5py.File(os.path.join(d, "results.h5"), "r") as b:
                diff = differences(a, b)
            print(f"{n} ranks: " + ("identical to the serial results" if not diff
                                    else "DIFFERS: " + ", ".join(diff[:10])))
            bad += bool(diff)
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
