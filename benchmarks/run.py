"""`make bench`: run every benchmark on one core and print its figures."""

from __future__ import annotations

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_plant


def main() -> None:
    r = bench_plant.run()
    print(f"plant kernel compile/cache load: {r['compile_s']:.2f} s")
    print(
        f"one vehicle, full model, all effects: {r['single_steps_per_s']:,.0f} steps/s "
        "(target 1,000,000)"
    )
    print(
        f"batch of 1000 vehicles: {r['batch_vehicle_steps_per_s']:,.0f} vehicle-steps/s "
        "(target 1,000,000)"
    )


if __name__ == "__main__":
    main()
