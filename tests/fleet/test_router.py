"""Session modes, Zenoh config files and ``hexapod router`` (issue 19, part 1)."""

from __future__ import annotations

import argparse
import signal
import time
from pathlib import Path

import pytest
import zenoh

from robot_core.bus.router import DEFAULT_ROUTER_ENDPOINT, router_endpoints
from robot_core.bus.session import (
    Endpoints,
    SessionMode,
    add_endpoint_arguments,
    endpoints_from_args,
    open_session,
    zenoh_config,
)
from tests.processes import REPO, free_port, spawn, wait_for

DEPLOY = REPO / "deploy" / "zenoh"


def _parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_endpoint_arguments(parser)
    return parser.parse_args(list(argv))


def test_no_flags_keep_the_one_machine_defaults() -> None:
    assert endpoints_from_args(_parse(), Endpoints.robot_default()) == Endpoints.robot_default()
    config = zenoh_config(endpoints_from_args(_parse(), Endpoints.console_default()))
    assert config.get_json("mode") == '"peer"'


def test_client_mode_needs_a_router_to_connect_to() -> None:
    with pytest.raises(ValueError, match="--mode client needs a router"):
        endpoints_from_args(_parse("--mode", "client"), Endpoints.robot_default())
    endpoints = endpoints_from_args(
        _parse("--mode", "client", "--connect", "tcp/10.0.0.1:7447"), Endpoints.robot_default()
    )
    config = zenoh_config(endpoints)
    assert config.get_json("mode") == '"client"'
    assert config.get_json("connect/endpoints") == '["tcp/10.0.0.1:7447"]'


def test_a_config_file_is_the_base_and_flags_replace_its_endpoints() -> None:
    file = str(DEPLOY / "robot-client.json5")
    from_file = zenoh_config(endpoints_from_args(_parse("--zenoh-config", file), Endpoints()))
    assert from_file.get_json("mode") == '"client"'
    assert from_file.get_json("connect/endpoints") == '["tcp/10.0.0.1:7447"]'
    assert from_file.get_json("transport/link/tx/lease") == "1000"
    flagged = zenoh_config(
        endpoints_from_args(
            _parse("--zenoh-config", file, "--connect", "tcp/127.0.0.1:9"), Endpoints()
        )
    )
    assert flagged.get_json("connect/endpoints") == '["tcp/127.0.0.1:9"]'
    assert flagged.get_json("transport/link/tx/lease") == "1000"


@pytest.mark.parametrize("name", sorted(p.name for p in DEPLOY.glob("*.json5")))
def test_every_deploy_config_file_loads(name: str) -> None:
    config = zenoh_config(Endpoints(config_file=DEPLOY / name))
    assert config.get_json("scouting/multicast/enabled") == "false"


def test_bad_config_files_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no such file"):
        Endpoints(config_file=tmp_path / "missing.json5")
    bad = tmp_path / "bad.json5"
    bad.write_text('{mode: "client" oops')
    with pytest.raises(ValueError, match=r"bad\.json5"):
        zenoh_config(Endpoints(config_file=bad))


def test_router_listens_on_every_address_by_default() -> None:
    args = argparse.Namespace(listen=None, connect=None, zenoh_config=None)
    assert router_endpoints(args).listen == (DEFAULT_ROUTER_ENDPOINT,)
    assert router_endpoints(args).mode is SessionMode.ROUTER


def _client(endpoint: str) -> zenoh.Session:
    return open_session(Endpoints(connect=(endpoint,), mode=SessionMode.CLIENT))


def test_clients_talk_only_through_the_router_and_find_it_again_after_a_restart(
    tmp_path: Path,
) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    args = ["-m", "robot_core.bus.router", "--listen", endpoint]
    router = spawn("router", args, tmp_path)
    sessions: list[zenoh.Session] = []
    try:
        wait_for(lambda: "listening on" in router.log(), 20.0, "the router to listen")
        robot, console = _client(endpoint), _client(endpoint)
        sessions += [robot, console]
        subscriber = console.declare_subscriber("hexapod/r1/state")
        token = robot.liveliness().declare_token("hexapod/r1/alive")

        def delivered() -> bool:
            robot.put("hexapod/r1/state", b"x")
            time.sleep(0.05)
            return subscriber.try_recv() is not None

        wait_for(delivered, 5.0, "a sample through the router")
        wait_for(lambda: "robot r1 online" in router.log(), 5.0, "the router to log r1")
        assert router.stop(signal.SIGTERM, timeout_s=3.0) == 0, router.log()
        assert "router stopped" in router.log()
        # Control: with the router gone nothing gets through.
        assert not any(delivered() for _ in range(10))
        router = spawn("router", args, tmp_path)
        wait_for(delivered, 15.0, "a sample after the router restarted")
        alive = [str(r.ok.key_expr) for r in console.liveliness().get("hexapod/*/alive") if r.ok]
        assert alive == ["hexapod/r1/alive"]
        token.undeclare()
    finally:
        for session in sessions:
            session.close()
        router.stop(signal.SIGTERM)
