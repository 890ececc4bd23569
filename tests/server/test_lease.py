"""The lease book alone: who may command, take-over policies, expiry (time passed in)."""

from __future__ import annotations

import pytest

from hexapod.server.lease import LeaseBook, LeaseError, NotHolder, TakeOutcome, UnknownClient
from robot_core.config import LeaseConfig
from robot_core.errors import ConfigError

R = "hexapod"


def _book(policy: str = "immediate") -> LeaseBook:
    return LeaseBook(LeaseConfig(take_policy=policy, timeout_s=2.0, ask_timeout_s=10.0))


def test_a_free_lease_lets_anyone_command_a_held_one_only_the_holder() -> None:
    book = _book()
    a = book.register("booth laptop", 0.0)
    b = book.register("phone", 0.0)
    assert book.require(R, b.client_id) == "phone"  # free: anyone
    assert book.require(R, None) == ""
    assert book.take(R, a.client_id, 1.0) is TakeOutcome.GRANTED
    assert book.require(R, a.client_id) == "booth laptop"
    with pytest.raises(NotHolder, match="'booth laptop' has control of 'hexapod'"):
        book.require(R, b.client_id)
    with pytest.raises(NotHolder):
        book.require(R, None)
    view = book.view(R, b.client_id)
    assert view.holder_name == "booth laptop" and not view.you_hold
    assert book.view(R, a.client_id).you_hold


def test_immediate_policy_takes_over_at_once() -> None:
    book = _book("immediate")
    a, b = book.register("a", 0.0), book.register("b", 0.0)
    book.take(R, a.client_id, 0.0)
    assert book.take(R, b.client_id, 0.5) is TakeOutcome.GRANTED
    assert book.view(R, None).holder_name == "b"
    with pytest.raises(NotHolder):
        book.require(R, a.client_id)


def test_ask_policy_waits_for_the_holder_or_the_ask_timeout() -> None:
    book = _book("ask")
    a, b = book.register("a", 0.0), book.register("b", 0.0)
    book.take(R, a.client_id, 0.0)
    assert book.take(R, b.client_id, 0.5) is TakeOutcome.ASKED
    assert book.view(R, a.client_id).requested_by == "b"
    assert book.view(R, None).holder_name == "a"  # control: not taken yet
    with pytest.raises(NotHolder):
        book.answer(R, b.client_id, True, 0.6)  # only the holder answers
    book.answer(R, a.client_id, False, 0.7)
    assert book.view(R, None).requested_by is None and book.view(R, None).holder_name == "a"
    book.take(R, b.client_id, 1.0)
    book.answer(R, a.client_id, True, 1.1)
    assert book.view(R, None).holder_name == "b"
    # unanswered: granted after ask_timeout_s (the holder keeps heart-beating)
    book.take(R, a.client_id, 2.0)
    for t in (3.0, 4.5, 6.0, 7.5, 9.0, 10.5, 11.9):
        book.heartbeat(b.client_id, t)
        book.heartbeat(a.client_id, t)
        book.expire(t)
    assert book.view(R, None).holder_name == "b"
    book.heartbeat(b.client_id, 12.1)
    book.heartbeat(a.client_id, 12.1)
    book.expire(12.1)
    assert book.view(R, None).holder_name == "a"


def test_the_lease_is_lost_after_timeout_s_without_heartbeat() -> None:
    book = _book()
    a = book.register("a", 0.0)
    book.take(R, a.client_id, 0.0)
    book.heartbeat(a.client_id, 1.5)
    assert book.expire(3.4) == []  # 1.9 s silent: kept
    lost = book.expire(3.6)
    assert [(x.robot_id, x.holder_name) for x in lost] == [(R, "a")]
    assert book.view(R, None).holder_name is None
    assert book.expire(3.8) == []  # reported once


def test_end_release_and_bad_input() -> None:
    book = _book()
    a, b = book.register("a", 0.0), book.register("b", 0.0)
    book.take(R, a.client_id, 0.0)
    with pytest.raises(NotHolder):
        book.release(R, b.client_id)
    assert book.end(R) == "a" and book.view(R, None).holder_name is None
    with pytest.raises(UnknownClient, match="register with POST /api/clients"):
        book.take(R, "nope", 0.0)
    with pytest.raises(LeaseError, match="must not be empty"):
        book.register("  ", 0.0)
    with pytest.raises(LeaseError, match="at most 40"):
        book.register("x" * 41, 0.0)
    with pytest.raises(ConfigError, match=r"lease\.take_policy must be one of immediate, ask"):
        LeaseConfig(take_policy="vote")


def test_a_server_stall_is_not_the_holders_silence() -> None:
    book = _book()
    a = book.register("a", 0.0)
    book.take(R, a.client_id, 0.0)
    book.excuse(3.0)
    assert book.expire(4.0) == []  # 4 s since the heartbeat, 3 of them the server's stall
    assert [x.holder_name for x in book.expire(5.1)] == ["a"]  # control: 2.1 s of silence
