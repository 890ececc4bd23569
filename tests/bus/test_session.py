import argparse

import pytest

from robot_core.bus.session import (
    DEFAULT_ENDPOINT,
    Endpoints,
    add_endpoint_arguments,
    endpoints_from_args,
    zenoh_config,
)


def test_config_is_peer_mode_without_multicast_and_with_the_given_endpoints() -> None:
    config = zenoh_config(Endpoints(connect=("tcp/10.0.0.2:7447",), listen=("tcp/0.0.0.0:7448",)))
    assert config.get_json("mode") == '"peer"'
    assert config.get_json("scouting/multicast/enabled") == "false"
    assert config.get_json("connect/endpoints") == '["tcp/10.0.0.2:7447"]'
    assert config.get_json("listen/endpoints") == '["tcp/0.0.0.0:7448"]'


def test_defaults_are_explicit_loopback_endpoints() -> None:
    assert DEFAULT_ENDPOINT == "tcp/127.0.0.1:7447"
    assert Endpoints.robot_default().listen == (DEFAULT_ENDPOINT,)
    assert Endpoints.console_default().connect == (DEFAULT_ENDPOINT,)


@pytest.mark.parametrize("bad", ["127.0.0.1:7447", "tcp/", "tcp/localhost", ""])
def test_malformed_endpoints_are_refused_with_the_expected_shape(bad: str) -> None:
    with pytest.raises(ValueError, match="tcp/<host>:<port>"):
        Endpoints(connect=(bad,))


def test_command_line_endpoints_replace_the_default() -> None:
    parser = argparse.ArgumentParser()
    add_endpoint_arguments(parser)
    none = parser.parse_args([])
    assert endpoints_from_args(none, Endpoints.robot_default()) == Endpoints.robot_default()
    args = parser.parse_args(["--connect", "tcp/1.2.3.4:1", "--connect", "tcp/1.2.3.5:2"])
    assert endpoints_from_args(args, Endpoints.robot_default()) == Endpoints(
        connect=("tcp/1.2.3.4:1", "tcp/1.2.3.5:2")
    )
