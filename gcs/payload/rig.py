"""ArduCopter SITL and the payload that rides along it, started and stopped as one.

SITL boots at the procedure's home with parameters that make the rig what a GPS-denied
copter with a LiDAR is (written into SITL's own working directory and loaded after
copter.parm): SERIAL1 speaks MAVLink 2 and streams truth and estimate to the payload;
the GPS is the payload's drifting one (``GPS_TYPE 14``); the compass is told a
declination ``heading_error_deg`` off (``COMPASS_AUTODEC 0``), so the EKF's north is
turned; the GCS failsafe is on (``FS_GCS_ENABLE``), as a vehicle flown beyond sight must
have it. The payload process (``python -m gcs.payload``) connects to SERIAL1 before the
EKF needs a fix. ``record()`` reads back what it wrote: where SITL's truth had the vehicle.
"""

from __future__ import annotations

import contextlib
import json
import math
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gcs.sitl import Sitl, SitlDied, SitlError
from missions.airframe import Airframe

GCS_FAILSAFE_RTL = 1  # FS_GCS_ENABLE 1: RTL when the GCS's heartbeats stop for FS_GCS_TIMEOUT (5 s)


@dataclass(frozen=True)
class RigConfig:
    speedup: float = 5.0
    drift_offset_m: tuple[float, float] = (3.0, -4.0)  # east, north: 5 m, built up in the climb-out
    heading_error_deg: float = 5.0  # the EKF's north, turned by a declination set this far off
    drift_ramp_s: float = 15.0
    gcs_failsafe: int = GCS_FAILSAFE_RTL
    seed: int = 0

    def parameters(self) -> dict[str, float]:
        return {
            "SERIAL1_PROTOCOL": 2,  # MAVLink 2: CAMERA_IMAGE_CAPTURED (id 263) does not fit MAVLink 1
            "SR1_EXTRA1": 10,  # ATTITUDE and SIMSTATE (the truth)
            "SR1_POSITION": 10,  # LOCAL_POSITION_NED, GLOBAL_POSITION_INT
            "GPS_TYPE": 14,  # MAVLink GPS_INPUT: the payload's drifting fix
            "COMPASS_AUTODEC": 0,
            "COMPASS_DEC": math.radians(self.heading_error_deg),  # SITL's field has ~0 deg here
            "FS_GCS_ENABLE": self.gcs_failsafe,
        }


@dataclass(frozen=True)
class TruthSample:
    boot_ms: int
    true_map_m: np.ndarray
    local_enu_m: np.ndarray
    armed: bool
    custom_mode: int | None


def roof_crossing(samples: list[TruthSample], roof_z_m: float) -> np.ndarray | None:
    """The true position where the track last came down through ``roof_z_m`` (see
    ``SitlRig.roof_crossing``)."""
    for before, after in zip(reversed(samples[:-1]), reversed(samples[1:]), strict=True):
        z0, z1 = before.true_map_m[2], after.true_map_m[2]
        if z0 > roof_z_m >= z1:
            f = (z0 - roof_z_m) / (z0 - z1)
            return before.true_map_m + f * (after.true_map_m - before.true_map_m)
    return None


class SitlRig:
    """``SitlRig.start(procedure)``; ``stop()`` or a ``with`` block ends SITL and the payload."""

    def __init__(self, sitl: Sitl, payload: subprocess.Popen, config: RigConfig, record_path: Path) -> None:
        self.sitl, self.payload, self.config, self.record_path = sitl, payload, config, record_path
        self._read_to = 0  # bytes of the record read so far
        self._samples: list[TruthSample] = []
        self._scans: list[dict] = []

    @classmethod
    def start(
        cls, procedure: str | Path, config: RigConfig = RigConfig(), ready_timeout_s: float = 120.0
    ) -> SitlRig:
        from missions.procedures.procedure_file import load_procedure
        from planning.city.load import load_city

        spec = load_procedure(procedure)
        if spec.home_lat_lon is None:
            raise SitlError(f"{procedure}: the SITL rig needs [vehicle] home = [lat, lon]")
        city = load_city(spec.map_path, crs=spec.map_crs)
        home_amsl = float(city.frame.to_geodetic(spec.home_map_m(city))[2])
        lat, lon = spec.home_lat_lon[:2]
        parm_dir = Path(tempfile.mkdtemp(prefix="vantage-rig-"))
        parm = parm_dir / "rig.parm"
        parm.write_text("".join(f"{k} {v:.8g}\n" for k, v in config.parameters().items()))
        try:
            sitl = _sitl_with_serial1(config.speedup, (lat, lon, home_amsl, 0.0), parm)
        finally:
            parm.unlink()
            parm_dir.rmdir()
        record = sitl.workdir / "payload.jsonl"
        args = [sys.executable, "-m", "gcs.payload", "--connect", sitl.serial1_url]
        args += ["--procedure", str(Path(procedure).resolve()), "--files-dir", str(sitl.workdir / "payload")]
        args += [
            "--record",
            str(record),
            "--speedup",
            f"{config.speedup:g}",
            "--home-amsl-m",
            f"{home_amsl:g}",
        ]
        args += [
            "--drift-east-m",
            f"{config.drift_offset_m[0]:g}",
            "--drift-north-m",
            f"{config.drift_offset_m[1]:g}",
        ]
        args += ["--drift-ramp-s", f"{config.drift_ramp_s:g}", "--seed", str(config.seed)]
        log = (sitl.workdir / "payload.log").open("wb")
        payload = subprocess.Popen(
            args, cwd=sitl.workdir, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL
        )
        log.close()
        rig = cls(sitl, payload, config, record)
        try:
            rig.wait_ready(ready_timeout_s)
        except BaseException:
            rig.stop()
            raise
        return rig

    @property
    def url(self) -> str:
        return self.sitl.url

    def wait_ready(self, timeout_s: float) -> float:
        """Until the autopilot has a home (its EKF flies on the payload's fix), watching the
        payload meanwhile: without it SITL never gets a fix, and its death is the news."""
        started = time.monotonic()
        deadline = started + timeout_s
        while True:
            self.check_alive()
            try:
                self.sitl.wait_ready(min(10.0, max(deadline - time.monotonic(), 0.1)))
                break
            except SitlDied:
                raise
            except SitlError:
                if time.monotonic() >= deadline:
                    raise
        self.check_alive()
        return time.monotonic() - started

    def check_alive(self) -> None:
        self.sitl.check_alive()
        if self.payload.poll() is not None:
            raise SitlDied(f"the payload process ended ({self.payload.returncode}): {self.payload_log()}")

    def payload_log(self, limit: int = 1500) -> str:
        with contextlib.suppress(OSError):
            return (self.sitl.workdir / "payload.log").read_bytes()[-limit:].decode(errors="replace").strip()
        return ""

    # --- what the payload saw ------------------------------------------------------------
    def record(self) -> tuple[list[TruthSample], list[dict]]:
        """Truth samples and scans, as written so far (copies of the lists). The file is
        read on from where the last call stopped: tests poll this while the vehicle flies."""
        with contextlib.suppress(OSError), self.record_path.open("rb") as f:
            f.seek(self._read_to)
            for line in f:
                if not line.endswith(b"\n"):
                    break  # the line being written: read it next time
                self._read_to += len(line)
                row = json.loads(line)
                if "scan" in row:
                    self._scans.append(row["scan"])
                    continue
                self._samples.append(
                    TruthSample(
                        row["boot_ms"],
                        np.array(row["true_map_m"]),
                        np.array(row["local_enu_m"]),
                        bool(row["armed"]),
                        row["custom_mode"],
                    )
                )
        return list(self._samples), list(self._scans)

    def truth_now(self) -> TruthSample | None:
        samples, _ = self.record()
        return samples[-1] if samples else None

    def roof_crossing(self, roof_z_m: float) -> np.ndarray | None:
        """Where SITL's truth had the vehicle as it came down through ``roof_z_m`` (map
        frame), or None if it never did. SITL's world is flat, so a landing on a roof goes
        on down to SITL's ground: the roof's height is where the roof would have stopped
        it, and the horizontal error there is the landing's. Interpolated between the two
        samples (10 Hz of SITL time) either side."""
        samples, _ = self.record()
        return roof_crossing(samples, roof_z_m)

    # --- the end -------------------------------------------------------------------------
    def stop(self) -> None:
        """Both asked to end at once (SIGTERM), then waited for: an operator's Ctrl-C ends
        the rig within a second or two, not one timeout after the other."""
        if self.payload.poll() is None:
            self.payload.terminate()
        self.sitl.ask_to_end()
        try:
            self.payload.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.payload.kill()
            self.payload.wait(timeout=5)
        self.sitl.stop()

    def __enter__(self) -> SitlRig:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def _sitl_with_serial1(speedup: float, home, parm: Path, attempts: int = 3) -> Sitl:
    """A booted copter SITL whose SERIAL1 listens. A suite on a loaded machine once saw
    SERIAL1 stay closed for 30 s after SERIAL0 opened; another SITL, on another instance,
    is the cure, as ``Sitl.start`` does for SERIAL0."""
    for attempt in range(attempts):
        sitl = Sitl.start(Airframe.COPTER, speedup=speedup, home=home, defaults=(parm,))
        try:
            sitl.wait_serial1()
        except BaseException as exc:
            sitl.stop()
            if not isinstance(exc, SitlError) or attempt == attempts - 1:
                raise
            continue
        return sitl
    raise SitlError("no SITL attempts")  # attempts < 1
