"""The cost of one FMI communication step from FMPy (BENCHMARKS.md, "C ABI and FMU"):
an FMU of the quadrotor made by `vtol fmu`, one instance stepped by the engine step with
(a) doStep alone and (b) setFloat64 of the four rotor commands, doStep and getFloat64 of
twelve outputs, as a co-simulation master does each step. Median and minimum over rounds
of CPU time (time.process_time), in microseconds per communication step.

    python plugins/capi/bench/fmpy_dostep.py target/quadrotor.fmu [--steps 20000] [--rounds 5]
"""

import argparse
import shutil
import statistics
import tempfile
import time

import fmpy
from fmpy.fmi3 import FMU3Slave


def main():
    p = argparse.ArgumentParser()
    p.add_argument("fmu")
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--rounds", type=int, default=5)
    args = p.parse_args()
    md = fmpy.read_model_description(args.fmu)
    h = float(md.coSimulation.fixedInternalStepSize)
    unzipped = fmpy.extract(args.fmu, tempfile.mkdtemp(prefix="vtol-fmu-bench-"))
    commands = [v for v in md.modelVariables if v.causality == "input" and v.name.endswith("_cmd")]
    inputs = [v.valueReference for v in commands]
    u = [float(v.start) for v in commands]
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"][:12]

    def run(with_io):
        s = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        s.instantiate()
        s.enterInitializationMode()
        s.exitInitializationMode()
        t = 0.0
        t0 = time.process_time()
        for _ in range(args.steps):
            if with_io:
                s.setFloat64(inputs, u)
            s.doStep(t, h)
            if with_io:
                s.getFloat64(outputs)
            t += h
        dt = (time.process_time() - t0) / args.steps
        s.terminate()
        s.freeInstance()
        return dt * 1e6

    for name, io in [("doStep", False), ("setFloat64(4) + doStep + getFloat64(12)", True)]:
        xs = [run(io) for _ in range(args.rounds)]
        print(f"{name:42s} median {statistics.median(xs):8.3f} us  min {min(xs):8.3f} us per communication step ({h} s)")
    shutil.rmtree(unzipped, ignore_errors=True)


if __name__ == "__main__":
    main()
