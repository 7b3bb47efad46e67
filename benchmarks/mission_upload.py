"""Mission upload over a lossy link: Vantage beside MAVSDK's own MissionRaw.upload_mission
and, against real ArduCopter SITL, beside MAVProxy's ``wp load``.

Run: .venv/bin/python benchmarks/mission_upload.py [--items 1000] [--seeds 2] [--losses 0,5,10,20,30]
     .venv/bin/python benchmarks/mission_upload.py --vehicle sitl --items 300,1000

``--vehicle sitl``: ArduCopter 4.0.7 SITL (``gcs.sitl``), a fresh one per loss level and
seed, its SERIAL0 behind the same lossy relay; the three clients upload in turn, and after
each a separate lossless link on SERIAL1 downloads the mission and compares it with the
file's items (success: the vehicle holds exactly them, whatever the client reported).
MAVProxy runs as its own program (``benchmarks/peers.py``); its upload starts once it
has fetched the parameters, and its time ends at its "Loaded N waypoints in" line
(the last item sent). MAVSDK is given the home at seq 0 as ArduPilot expects.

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
from gcs.mission_transfer import MissionClient, same_items, wire_items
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


def mavsdk_items(items) -> list:
    """Our items as MAVSDK's MissionRaw takes them (seq 0 marked current)."""
    from mavsdk.plugins.mission_raw import MissionItem

    return [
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
        for seq, it in enumerate(items)
    ]


def run_mavsdk(m: Mission, loss: float, seed: int) -> tuple[bool, float, str]:
    vehicle = MavsdkVehicle()
    try:
        with UdpRelay(("127.0.0.1", vehicle.port), faults(loss, seed)) as relay:
            gcs = MavsdkGcs(f"udpout://127.0.0.1:{relay.front_port}", timeout_s=15.0)
            try:
                items = mavsdk_items(m.items)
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


# --- real ArduCopter SITL -------------------------------------------------------------------


def _sitl_holds(sitl, m: Mission) -> str:
    """'' if the vehicle holds exactly the file's items (checked over lossless SERIAL1). A
    position may differ by 1e-7 deg (1 cm): MAVProxy reads the file's decimal text and
    truncates it to degE7."""
    from dataclasses import replace

    try:
        with Link.open(sitl.serial1_url) as link:
            client = MissionClient(link, link.wait_vehicle(10.0))
            got = list(client.download().items)
    except Exception as exc:
        return f"check failed: {exc}"[:60]
    if len(got) != len(m):
        return f"vehicle holds {len(got)} items, the file {len(m)}"
    snapped = [
        replace(g, x=a.x, y=a.y) if abs(g.x - a.x) <= 1 and abs(g.y - a.y) <= 1 else g
        for a, g in zip(m.items, got, strict=True)
    ]
    conv = client.conv
    return same_items(wire_items(m, conv), wire_items(m.with_items(snapped), conv), conv) or ""


def sitl_trial(m: Mission, loss: float, seed: int, clients: list[str]) -> dict[str, tuple[bool, float, str]]:
    from benchmarks.peers import MavproxyShell
    from gcs.sitl import Sitl

    out = {}
    parm = Path(__file__).with_name("serial1_mavlink2.parm")
    with Sitl.start("copter", speedup=1, defaults=(parm,)) as sitl:
        sitl.wait_ready()
        port = int(sitl.url.rsplit(":", 1)[1])
        for client in clients:
            with UdpRelay(("127.0.0.1", port), faults(loss, seed), back_sends=True) as relay:
                url = f"127.0.0.1:{relay.front_port}"
                t0, note = time.monotonic(), ""
                try:
                    if client == "vantage":
                        with Link.open(f"udpout:{url}") as link:
                            mc = MissionClient(link, link.wait_vehicle(15.0))
                            t0 = time.monotonic()
                            r = mc.upload(m)
                            out["vantage upload"] = (True, r.phases_s.get("upload", r.seconds), "")
                            out["rtt_s"] = (True, (r.rtt_ms or 0) / 1000, "")
                    elif client == "mavsdk":
                        note = _mavsdk_to_ardupilot(m, f"udpout://{url}")
                    else:
                        shell = MavproxyShell(f"udpout:{url}")
                        try:
                            shell.wait_for("Received", 120)  # its parameter download, first
                            path = Path(sitl.workdir) / "bench.waypoints"
                            from missions.formats import write_mission_file

                            write_mission_file(path, {"mission": m})
                            t0 = time.monotonic()
                            shell.send(f"wp load {path}")
                            if shell.wait_for(f"Loaded {len(m) + 1} waypoints in", 300) is None:
                                note = "no 'Loaded ... in' within 300 s"
                        finally:
                            shell.close()
                except Exception as exc:
                    note = str(exc)[:60]
                elapsed = time.monotonic() - t0
            time.sleep(1.0)
            diff = _sitl_holds(sitl, m)
            out[client] = (not diff and not note, elapsed, note or diff)
            sitl.check_alive()
    return out


def _mavsdk_to_ardupilot(m: Mission, url: str) -> str:
    gcs = MavsdkGcs(url, timeout_s=15.0)
    try:
        items = mavsdk_items(wire_items(m, "ardupilot"))  # home at seq 0, as ArduPilot keeps it
        try:
            gcs.mission_raw.upload_mission(items)
        except Exception as exc:
            return str(exc)[:60]
        return ""
    finally:
        gcs.close()


def main_sitl(args) -> None:
    clients = ["vantage", "mavsdk", "mavproxy"]
    shown = ["vantage upload", "vantage", "mavsdk", "mavproxy"]
    print(
        "ArduCopter 4.0.7 SITL behind a UDP relay, "
        f"{DELAY_S * 1000:.0f} ms one way; success = the vehicle holds exactly the file's items\n",
        flush=True,
    )
    print(
        "floor: one measured round trip (Vantage's smoothed RTT to SITL through the relay) per item;\n"
        "'vantage upload' is the protocol exchange alone, 'vantage' adds the verifying download\n",
        flush=True,
    )
    print(
        f"{'items':>5} {'loss %':>6} {'client':<15} {'success':>8} {'median s':>9} {'x floor':>8}  notes",
        flush=True,
    )
    for n in [int(v) for v in str(args.items).split(",")]:
        m = mission(n)
        for loss_pct in [int(v) for v in args.losses.split(",")]:
            runs = [sitl_trial(m, loss_pct / 100, seed, clients) for seed in range(args.seeds)]
            rtts = [r["rtt_s"][1] for r in runs if "rtt_s" in r]
            floor = (n + 1) * (statistics.median(rtts) if rtts else 2 * DELAY_S)
            for client in shown:
                rs = [r.get(client, (False, float("nan"), "no result")) for r in runs]
                ok = [r for r in rs if r[0]]
                med = statistics.median([r[1] for r in ok]) if ok else float("nan")
                notes = "; ".join(r[2] for r in rs if r[2])
                print(
                    f"{n:5d} {loss_pct:6d} {client:<15} {len(ok)}/{len(rs):>6} {med:9.1f} "
                    f"{med / floor:8.2f}  {notes}",
                    flush=True,
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--vehicle", choices=["mavsdk", "sitl"], default="mavsdk")
    ap.add_argument("--items", default="1000", help="item count (sitl: several, comma-separated)")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--losses", default="0,5,10,20,30")
    ap.add_argument("--skip-mavsdk", action="store_true")
    ap.add_argument(
        "--no-verify", action="store_true", help="Vantage trusts the final ACK (as MAVSDK's client)"
    )
    args = ap.parse_args()
    if args.vehicle == "sitl":
        main_sitl(args)
        return
    args.items = int(args.items)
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
