"""``hexapod scenario NAME --record FILE.mcap``: a scenario recorded in simulation time.

Every RobotCore the scenario builds (:data:`scenarios.harness.CORE_OBSERVERS`) is fed to one
recorder through :class:`~hexapod.recording.in_process.CoreFeed`; the scenario's JSON result is
stored in the file's metadata (``scenario``), so the recording can be checked against it.
"""

from __future__ import annotations

import argparse
import json

from hexapod.recording.in_process import CoreFeed
from hexapod.recording.options import recorder_from_args
from hexapod.scenarios import harness
from hexapod.scenarios.registry import ScenarioOptions, ScenarioResult, run_scenario
from robot_core.config import RobotConfig

SCENARIO_METADATA = "scenario"


def run_recorded(name: str, options: ScenarioOptions, args: argparse.Namespace) -> ScenarioResult:
    recorder = recorder_from_args(args, RobotConfig(), source=f"scenario {name}")
    feed = CoreFeed(recorder)
    harness.CORE_OBSERVERS.append(feed.attach)
    try:
        result = run_scenario(name, options)
        recorder.write_metadata(
            SCENARIO_METADATA, {"name": name, "seed": str(options.seed),
                                "result": json.dumps(result.to_json())}
        )  # fmt: skip
        return result
    finally:
        harness.CORE_OBSERVERS.remove(feed.attach)
        recorder.close()
