"""Linear stability of the vehicles against an independent textbook model of the same vehicle
(tests/textbook.py: wheelset lateral and yaw, bogie frames, car body, linear Kalker creep with
the vehicle's own contact; Wickens; Iwnicki's handbook).

    python benchmarks/textbook_stability.py [--vehicle freight_2axle --vehicle passenger_coach]

prints, on rigid track, the hunting mode (frequency, damping ratio) of tcsim's linearization
(tcsim.stability.Linearization), of the textbook model and of the textbook model without spin
creep over speed, and their linear critical speeds.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from tcsim.model.parameters import builtin, load_track, load_vehicle
from tcsim.stability import Linearization, linear_critical_speed
from tcsim.units import ms

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from textbook import Textbook, tangent  # noqa: E402

GRIDS = {"freight_2axle": np.arange(10.0, 125.0, 10.0),
         "passenger_coach": np.arange(200.0, 461.0, 20.0)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--vehicle", action="append", help="built-in vehicle (repeatable)")
    args = parser.parse_args()
    track = load_track(builtin("track", "rigid"))
    for name in args.vehicle or list(GRIDS):
        vehicle = load_vehicle(builtin("vehicle", name))
        grid = GRIDS.get(name, np.arange(20.0, 401.0, 20.0))
        lam, k_gy, f11, f22, f23, d_sin = tangent(vehicle)
        print(f"{name}: tangent conicity {lam:.4f}, K_gy {k_gy:.4g} N/m, spin stiffness "
              f"{-f23 * d_sin / vehicle.rolling_radius:.4g} N/m, f11 {f11:.4g} N, f22 {f22:.4g} N, "
              f"f23 {f23:.4g} N m (per wheel)")
        zeta = {"tcsim": [], "textbook": [], "without spin": []}
        for kmh in grid:
            mode = Linearization(vehicle, track, ms(kmh)).hunting()
            f, z, _ = Textbook(vehicle, ms(kmh)).hunting()
            f0, z0, _ = Textbook(vehicle, ms(kmh), spin=False).hunting()
            for key, value in zip(zeta, (mode.damping_ratio, z, z0)):
                zeta[key].append(value)
            print(f"  {kmh:5.0f} km/h  tcsim {mode.frequency:5.2f} Hz {mode.damping_ratio:+.4f}   "
                  f"textbook {f:5.2f} Hz {z:+.4f}   without spin {f0:5.2f} Hz {z0:+.4f}",
                  flush=True)
        print("  linear critical speed [km/h]: " + ", ".join(
            f"{key} {linear_critical_speed(grid, z)}" for key, z in zeta.items()))


if __name__ == "__main__":
    main()
