"""A scripted perch-and-stare against real ArduCopter SITL: the same procedure file as
``perch_and_stare_sim.py``, flown by the autopilot itself, its GPS drifting 5 m and its
compass turned 5 degrees so only the roof-contour match finds the zone.

    VANTAGE_SITL_DIR=/path/to/sitl python examples/perch_and_stare_sitl.py [--out DIR]

The SITL rig (``gcs.payload.rig``) starts ArduCopter at the procedure's home with a LiDAR
payload on its SERIAL1 that casts scans from SITL's truth. The script connects on SERIAL0
as a GCS does, approves the descent only when the landing check says LAND, and prints
where the vehicle came down through the roof's height by SITL's truth (which the GCS
never reads). Without SITL it says where it looked and exits 10, as ``vantage sitl`` does.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from gcs.defaults import DATA_DIR
from gcs.payload.rig import SitlRig
from gcs.procedure_record import write_procedure_record
from gcs.sitl import missing_reason
from gcs.vehicle import Vehicle
from missions.procedures.procedure_file import load_procedure
from missions.procedures.state import Outcome
from planning.city.load import load_city
from planning.errors import ExitCode

PROCEDURE = DATA_DIR / "procedures" / "parliament_house.toml"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/perch_and_stare_sitl", help="where the record goes")
    out = Path(ap.parse_args().out)
    reason = missing_reason("copter")
    if reason is not None:
        print(f"no SITL: {reason}", file=sys.stderr)
        return int(ExitCode.SITL_FAILED)
    spec = load_procedure(PROCEDURE)
    city = load_city(spec.map_path)
    with SitlRig.start(PROCEDURE) as rig:
        print(f"  SITL and its payload up; the GCS joins on {rig.url}")
        # heartbeats at 1 Hz of SITL's own clock: its GCS failsafe counts its time
        with Vehicle.connect(rig.url, wait_s=15.0, heartbeat_hz=rig.config.speedup) as vehicle:
            procedure = spec.build(
                vehicle,
                city,
                out / "scans",
                approve=lambda request: request.report.land,  # the operator's part, scripted
                target=spec.target(city),
                on_transition=lambda t: print(f"  {t.t_s:6.1f} s  {t.state:<11} {t.reason}"),
            )
            result = procedure.run()
        crossing = None
        if result.zone_centre_map_m is not None:
            crossing = rig.roof_crossing(result.zone_centre_map_m[2])
    files = write_procedure_record(out, procedure, result, city)
    print(f"{result.outcome.upper()}: {result.reason}")
    if crossing is not None:
        error = float(np.hypot(*(crossing[:2] - np.asarray(result.zone_centre_map_m[:2]))))
        print(f"  came down through the roof's height {error:.2f} m from the zone centre (SITL's truth)")
    print("  files: " + ", ".join(files.values()))
    landed = result.outcome == Outcome.PERCHING and crossing is not None
    return int(ExitCode.OK if landed else ExitCode.NOT_FEASIBLE)


if __name__ == "__main__":
    sys.exit(main())
