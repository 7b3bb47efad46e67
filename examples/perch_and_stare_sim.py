"""A scripted perch-and-stare against the built-in simulator: the bundled procedure file
flown by a GPS-denied simulated copter whose own frame drifts off the map, the descent
approved by the script only when the landing check says LAND.

    python examples/perch_and_stare_sim.py [--out DIR]

It prints each transition as it happens and the outcome with the landed error by the
simulator's truth (which the GCS never reads), and writes the run's record
(``procedure.json``, ``landing.png``) into ``--out``.
"""

import argparse
from pathlib import Path

import numpy as np

from gcs.defaults import DATA_DIR
from gcs.procedure_record import write_procedure_record
from gcs.sim.config import SimConfig
from gcs.sim.estimate import DriftParams
from gcs.sim.in_process import start_simulated
from missions.procedures.procedure_file import load_procedure
from planning.city.load import load_city


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/perch_and_stare", help="where the record goes")
    out = Path(ap.parse_args().out)
    spec = load_procedure(DATA_DIR / "procedures" / "parliament_house.toml")
    city = load_city(spec.map_path)
    home = spec.home_map_m(city)
    drift = DriftParams(6.0, 8.0, seed=1)  # its own frame: up to 6 m and 8 degrees off the map
    start = (float(home[0]), float(home[1]))
    config = SimConfig(gps_denied=True, speedup=20.0, drift=drift, home_map_m=start)
    with start_simulated(city, config) as session:
        procedure = spec.build(
            session.vehicle,
            city,
            out / "scans",
            approve=lambda request: request.report.land,  # the operator's part, scripted
            target=spec.target(city),
            home_map_m=home,
            on_transition=lambda t: print(f"  {t.t_s:6.1f} s  {t.state:<11} {t.reason}"),
        )
        result = procedure.run()
        truth = session.sim.true_position_m
    files = write_procedure_record(out, procedure, result, city)
    print(f"{result.outcome.upper()}: {result.reason}")
    if result.zone_centre_map_m is not None:
        error = float(np.hypot(*(truth[:2] - np.asarray(result.zone_centre_map_m[:2]))))
        print(f"  landed {error:.2f} m from the zone centre (the simulator's truth)")
    print("  files: " + ", ".join(files.values()))


if __name__ == "__main__":
    main()
