"""Mission upload over a lossy link: Vantage beside MAVSDK's own MissionRaw.upload_mission.

Run: .venv/bin/python benchmarks/mission_upload.py [--items 1000] [--seeds 2] [--losses 0,5,10,20,30]

Both clients upload the same mission to MAVSDK's vehicle-side MissionRawServer through
the same UDP relay (20 ms one way, 2 ms jitter, the given loss each way, seeded). A fresh
server and relay per trial. Vantage's "upload s" is the protocol exchange alone (what
MAVSDK's figure measures); "verified s" adds the download that proves the vehicle holds
the mission, which is how Vantage reports success by default. MAVSDK's client does not
verify. The lock-step protocol's floor is one round trip per item.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.link import Link
from gcs.mission_transfer import MissionClient
from gcs.mock_links import FaultModel, UdpRelay
from missions.items import Mission, takeoff, waypoint
from tests.mavsdk_peers import MavsdkGcs, MavsdkVehicle

DELAY_S = 0.020


def mission(n: int) -> Mission:
    items = [takeoff(1.2841, 103.8515, 20.0)]
    items += [
        waypoint(1.2841 + 1e-5 * i, 103.8515 + 2e-5 * (i % 50), 30.0 + 0.5 * (i % 7)) for i in range(n - 1)
    ]
    return Mission(tuple(items))


def faults(loss: float, seed: int) -> FaultModel:
    return FaultModel(drop=loss, delay_s=DELAY_S, jitter_s=0.002, seed=seed)


def run_vantage(m: Mission, loss: float, seed: int, verify: bool = True) -> tuple[bool, float, float, str]:
    vehicle = MavsdkVehicle()
    try:
        with (
            UdpRelay(("127.0.0.1", vehicle.port), faults(loss, seed)) as relay,
            Link.open(f"udpout:127.0.0.1:{relay.front_port}") as link,
        ):
            client = MissionClient(link, link.wait_vehicle(15.0))
            try:
                r = client.upload(m, verify=verify)
            except Exception as exc:
                return False, float("nan"), float("nan"), str(exc)[:60]
            # MAVSDK reports the incoming mission from its own thread: give it the same 2 s
            # as the MAVSDK client's run below
            deadline = time.monotonic() + 2
            while not vehicle.incoming and time.monotonic() < deadline:
                time.sleep(0.01)
            got = len(vehicle.incoming[-1][1].mission_items) if vehicle.incoming else 0
            if got != len(m):
                return False, r.phases_s.get("upload", r.seconds), r.seconds, f"server holds {got} items"
            return (r.verified or not verify), r.phases_s.get("upload", r.seconds), r.seconds, ""
    finally:
        vehicle.close()


def run_mavsdk(m: Mission, loss: float, seed: int) -> tuple[bool, float, str]:
    from mavsdk.plugins.mission_raw import MissionItem

    vehicle = MavsdkVehicle()
    try:
        with UdpRelay(("127.0.0.1", vehicle.port), faults(loss, seed)) as relay:
            gcs = MavsdkGcs(f"udpout://127.0.0.1:{relay.front_port}", timeout_s=15.0)
            try:
                items = [
                    MissionItem(
                        seq,
                        it.frame,
                        it.command,
                        int(seq == 0),
                        int(it.autocontinue),
                        it.param1,
                        it.param2,
                        it.param3,
                        it.param4,
                        it.x,
                        it.y,
                        it.z,
                        0,
                    )
                    for seq, it in enumerate(m.items)
                ]
                t = time.monotonic()
                try:
                    gcs.mission_raw.upload_mission(items)
                except Exception as exc:
                    return False, time.monotonic() - t, str(exc)[:60]
                elapsed = time.monotonic() - t
                deadline = time.monotonic() + 2
                while not vehicle.incoming and time.monotonic() < deadline:
                    time.sleep(0.01)
                ok = bool(vehicle.incoming) and len(vehicle.incoming[-1][1].mission_items) == len(m)
                return ok, elapsed, ""
            finally:
                gcs.close()
    finally:
        vehicle.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--items", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--losses", default="0,5,10,20,30")
    ap.add_argument("--skip-mavsdk", action="store_true")
    ap.add_argument(
        "--no-verify", action="store_true", help="Vantage trusts the final ACK (as MAVSDK's client)"
    )
    args = ap.parse_args()
    m = mission(args.items)
    floor = args.items * 2 * DELAY_S
    print(
        f"{args.items} items, {DELAY_S * 1000:.0f} ms one way; floor (one round trip per item) "
        f"{floor:.1f} s; MAVSDK 4.1 measured in the issue for 200 items: 10.2 s / 23-25 s / "
        f"32-35 s at 0/5/10 % loss, failing at 20 and 30 %\n",
        flush=True,
    )
    print(
        f"{'loss %':>6} {'client':<8} {'success':>8} {'upload s (median)':>18} {'x floor':>8} "
        f"{'verified s':>11}  notes",
        flush=True,
    )
    for loss_pct in [int(v) for v in args.losses.split(",")]:
        loss = loss_pct / 100
        v_runs = [run_vantage(m, loss, seed, not args.no_verify) for seed in range(args.seeds)]
        ok = [r for r in v_runs if r[0]]
        up = statistics.median([r[1] for r in ok]) if ok else float("nan")
        tot = statistics.median([r[2] for r in ok]) if ok else float("nan")
        notes = "; ".join(r[3] for r in v_runs if r[3])
        print(
            f"{loss_pct:6d} {'vantage':<8} {len(ok)}/{len(v_runs):>6} {up:18.1f} {up / floor:8.2f} "
            f"{tot:11.1f}  {notes}",
            flush=True,
        )
        if args.skip_mavsdk:
            continue
        s_runs = [run_mavsdk(m, loss, seed) for seed in range(args.seeds)]
        ok = [r for r in s_runs if r[0]]
        up = statistics.median([r[1] for r in ok]) if ok else float("nan")
        notes = "; ".join(r[2] for r in s_runs if r[2])
        print(
            f"{loss_pct:6d} {'mavsdk':<8} {len(ok)}/{len(s_runs):>6} {up:18.1f} {up / floor:8.2f} "
            f"{'-':>11}  {notes}",
            flush=True,
        )


if __name__ == "__main__":
    main()
