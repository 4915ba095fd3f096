#!/usr/bin/env python3
"""`mpirun -np N shiprk run SCENE` against the serial `shiprk run SCENE` (docs/parallel.md):
the results files must hold the same bits in every dataset and attribute but the run's wall
time. Usage: mpirun_cli.py SHIPRK MPIEXEC SCENE RANKS...

A rank count N:M stops the run at N ranks by SIGTERM to mpirun (after its first progress line;
mpirun forwards it to every rank, which checkpoint and stop), continues it at M ranks with
--restart (M = 1: the serial command) and compares the finished results with the serial run's.
With --end-time T the scene is run with solver.end_time T (long enough for the signal)."""
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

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


def mpirun(mpiexec, n, shiprk):
    if n == 1:
        return [shiprk]
    return [mpiexec, "-np", str(n), "--oversubscribe", "--allow-run-as-root", shiprk]


def stop_at(cmd, log):
    """Runs cmd, sends SIGTERM after its first progress line; the stopped run's checkpoint."""
    with open(log, "w") as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT,
                             env=dict(os.environ, OMP_NUM_THREADS="1"))
        deadline = time.time() + 120
        while p.poll() is None and time.time() < deadline:
            if re.search(r"^step \d+ ", open(log).read(), re.M):
                p.send_signal(signal.SIGTERM)
                break
            time.sleep(0.05)
        p.wait(timeout=120)
    text = open(log).read()
    m = re.search(r"stopped by SIGTERM at step (\d+)", text)
    if not m:
        sys.exit(f"{' '.join(cmd)} was not stopped by SIGTERM ({p.returncode}):\n" + text)
    return int(m.group(1))


def main():
    args = sys.argv[1:]
    end_time = None
    if "--end-time" in args:
        k = args.index("--end-time")
        end_time = args[k + 1]
        del args[k:k + 2]
    shiprk, mpiexec, scene = args[:3]
    ranks = args[3:]
    with tempfile.TemporaryDirectory() as tmp:
        if end_time is not None:
            text = open(scene).read()
            text, n = re.subn(r"end_time: [0-9.e+-]+", f"end_time: {end_time}", text)
            if n != 1:
                sys.exit(f"{scene}: no single solver end_time to change")
            scene = os.path.join(tmp, os.path.basename(scene))
            open(scene, "w").write(text)
        serial = os.path.join(tmp, "serial")
        run([shiprk, "run", scene, "-o", serial, "-j", "1", "-q"], os.path.join(tmp, "serial.log"))
        bad = 0
        for spec in ranks:
            d = os.path.join(tmp, "np" + spec.replace(":", "to"))
            if ":" in spec:
                n, m = (int(r) for r in spec.split(":"))
                step = stop_at(mpirun(mpiexec, n, shiprk) + ["run", scene, "-o", d, "-j", "1"],
                               d + ".log")
                run(mpirun(mpiexec, m, shiprk) + ["run", scene, "-o", d, "-j", "1", "-q",
                                                  "--restart"], d + "-restart.log")
                what = f"stopped at step {step} at {n} ranks, continued at {m}"
            else:
                n = int(spec)
                run(mpirun(mpiexec, n, shiprk) + ["run", scene, "-o", d, "-j", "1", "-q"],
                    d + ".log")
                what = f"{n} ranks"
            with h5py.File(os.path.join(serial, "results.h5"), "r") as a, \
                    h5py.File(os.path.join(d, "results.h5"), "r") as b:
                diff = differences(a, b)
            print(f"{what}: " + ("identical to the serial results" if not diff
                                    else "DIFFERS: " + ", ".join(diff[:10])))
            bad += bool(diff)
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
