"""Times the FMU's doStep through fmpy's FMU2Slave at 0.01 s communication steps with
the FMU's defaults (steady start, 100 wake rows), free and rigid wake, flying at the
nominal airspeed and alpha 4 deg (at the default inputs, alpha 0, the symmetric
transport carries no lift and its wake no circulation): mean, median and 99th
percentile per doStep (`make bench-fmu`; figures, not a test).

Besides the wall time it takes, per doStep, the CPU time of the process (all
threads) and of the calling thread (`time.thread_time`): a slow step whose CPU
time is slow too is work the solver did; one whose CPU time is not is the machine
(the cores taken by other processes). With `--slow N` it lists the N slowest
steps of each wake model (number, wall, CPU, thread CPU, wake_panels) and
`--csv FILE` writes every step. Usage:
    fmu_dostep.py [FMU] [STEPS] [--slow N] [--csv FILE] [--wake free|rigid|both]
"""
import argparse
import math
import statistics
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ap = argparse.ArgumentParser()
ap.add_argument("fmu", nargs="?", default="target/fmu/transport.fmu")
ap.add_argument("steps", nargs="?", type=int, default=300)
ap.add_argument("--slow", type=int, default=0)
ap.add_argument("--csv")
ap.add_argument("--wake", default="both", choices=["free", "rigid", "both"])
args = ap.parse_args()
md = read_model_description(args.fmu)
refs = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(args.fmu)


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def quantile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


print("fmu doStep bench: load average", load())
rows = []
models = {"free": (True,), "rigid": (False,), "both": (True, False)}[args.wake]
for free in models:
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.setBoolean([refs["free_wake"]], [free])
    alpha = math.radians(4.0)
    speed = 40.0
    s.setReal([refs["u"], refs["w"], refs["theta"]],
              [speed * math.cos(alpha), speed * math.sin(alpha), alpha])
    c = time.perf_counter()
    s.enterInitializationMode()
    s.exitInitializationMode()
    init = (time.perf_counter() - c) * 1e3
    wall, cpu, thread, panels = [], [], [], []
    t = 0.0
    for _ in range(args.steps):
        c, p, th = time.perf_counter(), time.process_time(), time.thread_time()
        s.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
        wall.append((time.perf_counter() - c) * 1e3)
        cpu.append((time.process_time() - p) * 1e3)
        thread.append((time.thread_time() - th) * 1e3)
        panels.append(s.getInteger([refs["wake_panels"]])[0])
        t += 0.01
    s.terminate()
    s.freeInstance()
    label = "free" if free else "rigid"
    med = statistics.median(wall)
    p99 = quantile(wall, 0.99)
    cmed, c99 = statistics.median(cpu), quantile(cpu, 0.99)
    tmed, t99 = statistics.median(thread), quantile(thread, 0.99)
    print(f"fmu_{label}_ms_per_doStep = {statistics.mean(wall):.3f} (median {med:.3f}, "
          f"p99 {p99:.3f}, p99/median {p99 / med:.2f}, CPU {statistics.mean(cpu):.3f} ms per "
          f"doStep, all threads, {args.steps} steps of 0.01 s)")
    print(f"    CPU all threads: median {cmed:.3f}, p99 {c99:.3f}, p99/median {c99 / cmed:.2f}; "
          f"calling thread: median {tmed:.3f}, p99 {t99:.3f}, p99/median {t99 / tmed:.2f}; "
          f"wall/CPU {statistics.mean(wall) / statistics.mean(cpu):.2f}; initialization {init:.0f} ms; "
          f"load {load()}")
    if args.slow:
        order = sorted(range(len(wall)), key=lambda k: -wall[k])[:args.slow]
        print("    slowest: step wall cpu thread panels")
        for k in order:
            print(f"      {k:4d} {wall[k]:7.2f} {cpu[k]:7.2f} {thread[k]:7.2f} {panels[k]}")
    rows += [(label, k, wall[k], cpu[k], thread[k], panels[k]) for k in range(len(wall))]
if args.csv:
    with open(args.csv, "w") as f:
        f.write("wake,step,wall_ms,cpu_ms,thread_ms,wake_panels\n")
        for r in rows:
            f.write(f"{r[0]},{r[1]},{r[2]:.4f},{r[3]:.4f},{r[4]:.4f},{r[5]}\n")
