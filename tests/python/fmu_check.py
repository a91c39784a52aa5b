"""An FMI host no one here wrote, FMPy, on the FMU of `vtol fmu` (node/cli/tests/fmu.rs):

1. FMPy's own validation of the FMU (model description against the FMI 3.0 schema and rules);
2. `fmpy.simulate_fmu` with a rotor-speed step on one input (a step at --step-time of
   --delta, SI), communication step = the engine step: the final outputs;
3. two instances in one process, stepped alternately with different inputs, against each
   alone: they must not interfere (bit for bit).

Prints one JSON line: {"problems": [...], "final": {name: value}, "independent": bool, ...}.
"""

import argparse
import json
import shutil
import tempfile

import numpy as np
import fmpy
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu


def two_instances(path, md, vr, u0, delta, steps, h):
    """Instance a (with the step) and b (without), stepped alternately, then each alone."""
    unzipped = fmpy.extract(path, tempfile.mkdtemp(prefix="vtol-fmu-"))
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]

    def make(name):
        s = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    def run(slaves_inputs):
        slaves = [(make(f"i{k}"), u) for k, u in enumerate(slaves_inputs)]
        t = 0.0
        for _ in range(steps):
            for s, u in slaves:
                s.setFloat64([vr], [u])
                s.doStep(t, h)
            t += h
        out = [s.getFloat64(outputs) for s, _ in slaves]
        for s, _ in slaves:
            s.terminate()
            s.freeInstance()
        return out

    together = run([u0 + delta, u0])
    alone = run([u0 + delta])[0], run([u0])[0]
    shutil.rmtree(unzipped, ignore_errors=True)
    return together[0] == alone[0] and together[1] == alone[1] and together[0] != together[1]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("fmu")
    p.add_argument("--input", required=True, help="the input stepped")
    p.add_argument("--delta", type=float, required=True, help="its change, SI")
    p.add_argument("--step-time", type=float, required=True)
    p.add_argument("--stop-time", type=float, required=True)
    args = p.parse_args()

    problems = validate_fmu(args.fmu)
    md = fmpy.read_model_description(args.fmu)
    h = float(md.coSimulation.fixedInternalStepSize)
    inputs = {v.name: v for v in md.modelVariables if v.causality == "input"}
    u0 = float(inputs[args.input].start)
    # Every input as a column (the wind at 0, the others at their start: the trim).
    names = list(inputs)
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    base = [float(inputs[n].start) for n in names]
    k = names.index(args.input)
    after = list(base)
    after[k] = u0 + args.delta
    signal = np.array(
        [tuple([0.0] + base), tuple([args.step_time] + base), tuple([args.step_time] + after), tuple([args.stop_time] + after)],
        dtype=dtype,
    )
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    r = fmpy.simulate_fmu(args.fmu, stop_time=args.stop_time, output_interval=h, step_size=h, input=signal, output=outputs)
    final = {n: float(r[n][-1]) for n in outputs}
    independent = two_instances(args.fmu, md, inputs[args.input].valueReference, u0, args.delta, 50, h)
    print(json.dumps({"problems": problems, "final": final, "time": float(r["time"][-1]), "rows": len(r), "independent": independent}))


if __name__ == "__main__":
    main()
