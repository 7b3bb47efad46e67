"""The link's banner in the TUI: nothing while all is well, "LINK LOST" with its age and
the vehicle's own failsafe within 3 s of the last packet, the GCS heartbeat named when it
cannot be sent, and what a link says (another GCS with our id) in the log, not on the
terminal under the UI."""

from __future__ import annotations

import asyncio

from gcs.mock_links import FaultModel
from gcs.sim.config import SimConfig
from gcs.sim.in_process import start_simulated
from gcs.tui.app import VantageApp
from gcs.tui.link_banner import LinkBanner
from gcs.tui.link_inbox import LinkInbox
from tests.gcs.tui.test_tui import SIZE, SPEC, until


def test_a_cut_link_is_a_banner_within_three_seconds_naming_the_failsafe(singapore, tmp_path):
    inbox = LinkInbox()
    session = start_simulated(singapore, SimConfig(gcs_failsafe_s=5.0), notify=inbox)

    async def go():
        app = VantageApp(singapore, SPEC, session, out_dir=tmp_path, link_inbox=inbox)
        async with app.run_test(size=SIZE) as pilot:
            banner = app.query_one(LinkBanner)
            await until(pilot, lambda: session.vehicle.failsafe is not None, 10, "the failsafe read")
            await pilot.pause(0.6)
            assert not banner.display
            session.link.conn.set_faults(FaultModel(drop=1.0))  # the GCS's side goes dark
            session.sim.conn.set_faults(FaultModel(drop=1.0))
            cut = asyncio.get_running_loop().time()
            await until(pilot, lambda: banner.display, 5, "the banner")
            shown_after_s = asyncio.get_running_loop().time() - cut
            text = str(banner.render())
            assert "LINK LOST" in text and "vehicle 1" in text and "failsafe" in text
            # the banner's own decision: 1.5 s without a packet, a tenth-of-a-second check, and
            # what a loaded UI loop adds; the bound, from the cut, is 3 s
            assert banner.lost_at_age_s is not None and banner.lost_at_age_s < 2.5
            assert shown_after_s < 3.0
            assert app.sub_title.startswith("LINK LOST")  # the title no longer says the last state
            # the GCS heartbeat failing is named too
            session.link.conn.write = lambda _buf: (_ for _ in ()).throw(OSError("no route to host"))
            await until(pilot, lambda: "NOT SENT" in str(banner.render()), 5, "the heartbeat's fault")
            await until(pilot, lambda: any("could not be sent" in e for e in app.events), 3, "the log line")

    try:
        asyncio.run(go())
    finally:
        session.close()


def test_what_a_link_says_goes_to_the_log(singapore, tmp_path):
    inbox = LinkInbox()

    async def go():
        app = VantageApp(singapore, SPEC, out_dir=tmp_path, link_inbox=inbox)
        async with app.run_test(size=SIZE) as pilot:
            inbox("another ground station (system 255, component 0) uses this GCS's system id 255")
            await until(
                pilot, lambda: any("uses this GCS's system id" in e for e in app.events), 3, "the note"
            )

    asyncio.run(go())
