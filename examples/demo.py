"""`make demo`: the default aircraft's FMU in a real co-simulation through fmpy.

1. Trim: at the aircraft's nominal speed (the start value of `u`) and 2 deg angle of
   attack in level flight, find the elevator deflection with Cm = 0, using the FMU's
   own initial (steady) outputs and a secant iteration.
2. Manoeuvre: an elevator doublet (+2 deg then -2 deg about trim) with the flight
   state held, 100 Hz communication steps, free wake: the loads show the lag of the
   wake and the tail's response.
Prints a table and writes out/demo.png (and out/demo.csv).
"""

import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

OUT = Path(__file__).resolve().parents[1] / "out"
H = 0.01
T_END = 2.0
ALPHA = np.radians(2.0)
AMPLITUDE = np.radians(2.0)
SHOWN = ["CL", "CD", "Cm", "Fz", "My", "wake_panels"]


class Instance:
    def __init__(self, md, unzipped, name):
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()

    def set(self, values):
        self.fmu.setReal([self.vr[k] for k in values], list(values.values()))

    def get(self, names):
        reals = [n for n in names if n != "wake_panels"]
        out = dict(zip(reals, self.fmu.getReal([self.vr[n] for n in reals])))
        if "wake_panels" in names:
            out["wake_panels"] = self.fmu.getInteger([self.vr["wake_panels"]])[0]
        return out

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def flight(speed, delta_e):
    return {"u": speed * np.cos(ALPHA), "w": speed * np.sin(ALPHA), "theta": ALPHA,
            "delta_elevator": delta_e}


def trimmed_elevator(md, unzipped, speed):
    def cm(delta_e):
        inst = Instance(md, unzipped, "trim")
        inst.set(flight(speed, delta_e))
        inst.fmu.exitInitializationMode()
        value = inst.get(["Cm"])["Cm"]
        inst.close()
        return value

    d0, d1 = 0.0, np.radians(1.0)
    c0, c1 = cm(d0), cm(d1)
    for _ in range(4):
        if abs(c1) < 1e-10 or c1 == c0:
            break
        d0, d1, c0 = d1, d1 - c1 * (d1 - d0) / (c1 - c0), c1
        c1 = cm(d1)
    return d1, c1


def main(fmu_path):
    md = read_model_description(fmu_path)
    unzipped = extract(fmu_path)
    speed = next(float(v.start) for v in md.modelVariables if v.name == "u")
    delta_trim, cm_trim = trimmed_elevator(md, unzipped, speed)
    print(f"aircraft FMU {Path(fmu_path).name}: speed {speed:.1f} m/s, alpha "
          f"{np.degrees(ALPHA):.1f} deg, trim elevator {np.degrees(delta_trim):+.3f} deg "
          f"(Cm = {cm_trim:+.1e})")

    inst = Instance(md, unzipped, "demo")
    inst.set(flight(speed, delta_trim))
    inst.fmu.exitInitializationMode()
    rows = []
    t = 0.0
    n = int(round(T_END / H))
    for k in range(n + 1):
        t = k * H
        de = delta_trim + (AMPLITUDE if 0.2 <= t < 0.5 else -AMPLITUDE if 0.5 <= t < 0.8 else 0.0)
        if k > 0:
            inst.set(flight(speed, de_prev))
            inst.fmu.doStep(currentCommunicationPoint=t - H, communicationStepSize=H)
        rows.append([t, de] + [inst.get(SHOWN)[s] for s in SHOWN])
        de_prev = de
    inst.close()
    data = np.array(rows)

    print(f"{'t [s]':>6} {'de [deg]':>9} " + " ".join(f"{s:>11}" for s in SHOWN))
    for row in data[:: 10]:
        print(f"{row[0]:6.2f} {np.degrees(row[1]):9.3f} "
              + " ".join(f"{x:11.4f}" for x in row[2:-1]) + f" {int(row[-1]):11d}")

    OUT.mkdir(exist_ok=True)
    np.savetxt(OUT / "demo.csv", data, delimiter=",",
               header="time,delta_elevator," + ",".join(SHOWN), comments="")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    axes[0].plot(data[:, 0], np.degrees(data[:, 1]))
    axes[0].set_ylabel("elevator [deg]")
    axes[1].plot(data[:, 0], data[:, 2])
    axes[1].set_ylabel("CL")
    axes[2].plot(data[:, 0], data[:, 4])
    axes[2].set_ylabel("Cm")
    axes[3].plot(data[:, 0], data[:, 5], label="Fz")
    axes[3].set_ylabel("Fz [N] (body, down)")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True)
    fig.suptitle(f"{md.modelName}: elevator doublet at {speed:.0f} m/s, free wake")
    fig.tight_layout()
    fig.savefig(OUT / "demo.png", dpi=100)
    print(f"wrote {OUT / 'demo.png'} and {OUT / 'demo.csv'}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "target/fmu/transport.fmu")
