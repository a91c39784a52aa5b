"""The paper's Figure 15 from Python: required power against forward speed for each trim
strategy of the 17-effector Lift+Cruise, and the power-optimal trim (DynaPyVTOL paper,
section 6: the optimal trim over all effectors with free pitch, by the kernel search).

    pip install target/wheels/vtol-*.whl matplotlib
    python plugins/python/examples/figure15.py [--aircraft aircraft/lift_cruise.toml]
        [--speeds 0:70:2] [--output runs/python/figure15.png]

Each strategy is a fixed allocation of the 17 effectors to pilot controls (the file's
mixers: hover, airplane, both, both with the pitch held level) or the minimum-norm trim of
every effector; a strategy is plotted only where it trims. The optimal curve lies on or
under all of them: over-actuation bought with the optimiser.
"""

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vtol  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]


def speeds_of(spec: str) -> np.ndarray:
    start, stop, step = (float(v) for v in spec.split(":"))
    return np.arange(start, stop + step / 2, step)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--aircraft", default=str(ROOT / "aircraft" / "lift_cruise.toml"))
    p.add_argument("--speeds", default="0:70:2", help="START:STOP:STEP, m/s (inclusive)")
    p.add_argument("--output", default="runs/python/figure15.png")
    args = p.parse_args()

    ac = vtol.Aircraft.load(args.aircraft)
    speeds = speeds_of(args.speeds)
    t0 = time.perf_counter()
    points = vtol.optimal_trim(ac, list(speeds), criterion="power")
    seconds = time.perf_counter() - t0

    # One curve per strategy (NaN where it does not trim), then the optimum.
    names = [s["strategy"] for s in points[0]["strategies"]]
    curves = {n: np.full(len(speeds), np.nan) for n in names}
    optimal = np.full(len(speeds), np.nan)
    for k, point in enumerate(points):
        for s in point["strategies"]:
            if s["trimmed"]:
                curves[s["strategy"]][k] = s["total_power_w"] / 1e3
        if point["optimal"]["trimmed"]:
            optimal[k] = point["optimal"]["total_power_w"] / 1e3

    fig, ax = plt.subplots(figsize=(8, 5))
    for name, kw in curves.items():
        ax.plot(speeds, kw, marker=".", lw=1.2, label=name)
    ax.plot(speeds, optimal, color="tab:blue", lw=2.8, alpha=0.6, label="power optimal")
    ax.set_xlabel("forward speed (m/s)")
    ax.set_ylabel("required power (kW)")
    ax.set_title(f"{ac.name}: power against speed by trim strategy (paper Figure 15)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=120)

    print(f"{len(speeds)} optimal trims in {seconds:.2f} s; wrote {out}")
    print("speed_m_s  optimal_kw  " + "  ".join(f"{n}" for n in names))
    for k, s in enumerate(speeds):
        row = "  ".join("-" if np.isnan(curves[n][k]) else f"{curves[n][k]:.1f}" for n in names)
        print(f"{s:9.1f}  {optimal[k]:10.1f}  {row}")


if __name__ == "__main__":
    main()
