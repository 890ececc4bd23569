"""The control lease: at most one console client drives a robot, the others watch.

Pure bookkeeping with the time passed in (no I/O, no clock): :class:`LeaseBook` knows the
clients the server registered (it owns their identity: ids are random, made here), who holds
each robot's lease, and a pending take-over request under the ``ask`` policy. The server's
routes ask it; a periodic task calls :meth:`LeaseBook.expire` and stops a robot whose holder
went silent (issue 15; as Spot's lease and Viam's session heartbeat work).

A lease nobody holds lets any client command (scripts, the CLI); once a client holds it, every
command from another client is refused with the holder's name, except the e-stop, which
always works and, from a watcher, also ends the lease.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass, field
from enum import Enum

from robot_core.config import LeaseConfig, TakePolicy

#: Longest client name (characters).
NAME_MAX_CHARS = 40


class LeaseError(Exception):
    """A lease operation that cannot be done; the message is one sentence for the user."""


class UnknownClient(LeaseError):
    """The client id was never registered, or was forgotten after a long silence (HTTP 404;
    the page registers again)."""


class NotHolder(LeaseError):
    """The caller does not hold the lease it needs (HTTP 409 naming the holder)."""


class TakeOutcome(Enum):
    GRANTED = "granted"
    """The caller holds the lease now."""
    ASKED = "asked"
    """Policy ``ask``: the holder was asked; the caller waits."""


@dataclass
class Client:
    client_id: str
    name: str
    last_seen_s: float


@dataclass
class TakeRequest:
    client_id: str
    asked_s: float


@dataclass
class RobotLease:
    holder: str | None = None
    """The holder's client id."""
    since_s: float = 0.0
    request: TakeRequest | None = None


@dataclass(frozen=True)
class LeaseView:
    """What a client sees of one robot's lease."""

    robot_id: str
    holder_name: str | None
    held_since_s: float | None
    you_hold: bool
    requested_by: str | None
    """Name of a client waiting for the holder's answer (policy ``ask``)."""
    you_requested: bool
    policy: TakePolicy
    timeout_s: float


@dataclass(frozen=True)
class Lost:
    """A lease that ended because its holder stopped sending heartbeats."""

    robot_id: str
    holder_name: str
    silent_s: float


def check_name(name: str) -> str:
    """The trimmed client name; :class:`LeaseError` says what is wrong with it."""
    trimmed = name.strip()
    if not trimmed:
        raise LeaseError("the client name must not be empty")
    if len(trimmed) > NAME_MAX_CHARS:
        raise LeaseError(f"the client name must be at most {NAME_MAX_CHARS} characters")
    if not trimmed.isprintable():
        raise LeaseError("the client name must be printable characters")
    return trimmed


@dataclass
class LeaseBook:
    config: LeaseConfig
    clients: dict[str, Client] = field(default_factory=dict)
    leases: dict[str, RobotLease] = field(default_factory=dict)

    # --- clients ----------------------------------------------------------------------------

    def register(self, name: str, now_s: float) -> Client:
        client = Client(secrets.token_urlsafe(12), check_name(name), now_s)
        self.clients[client.client_id] = client
        return client

    def rename(self, client_id: str, name: str, now_s: float) -> Client:
        client = self.client(client_id)
        client.name = check_name(name)
        client.last_seen_s = now_s
        return client

    def client(self, client_id: str | None) -> Client:
        client = self.clients.get(client_id or "")
        if client is None:
            raise UnknownClient(
                "unknown client id: register with POST /api/clients first"
                if client_id
                else "no client id: send the X-Client-Id header (POST /api/clients gives one)"
            )
        return client

    def heartbeat(self, client_id: str, now_s: float) -> Client:
        client = self.client(client_id)
        client.last_seen_s = now_s
        return client

    # --- leases -----------------------------------------------------------------------------

    def _lease(self, robot_id: str) -> RobotLease:
        return self.leases.setdefault(robot_id, RobotLease())

    def holder(self, robot_id: str) -> Client | None:
        lease = self.leases.get(robot_id)
        if lease is None or lease.holder is None:
            return None
        return self.clients.get(lease.holder)

    def view(self, robot_id: str, client_id: str | None) -> LeaseView:
        lease = self._lease(robot_id)
        holder = self.holder(robot_id)
        requester = self.clients.get(lease.request.client_id) if lease.request else None
        return LeaseView(
            robot_id=robot_id,
            holder_name=holder.name if holder else None,
            held_since_s=lease.since_s if holder else None,
            you_hold=holder is not None and holder.client_id == client_id,
            requested_by=requester.name if requester else None,
            you_requested=requester is not None and requester.client_id == client_id,
            policy=self.config.policy,
            timeout_s=self.config.timeout_s,
        )

    def _grant(self, lease: RobotLease, client_id: str, now_s: float) -> None:
        lease.holder = client_id
        lease.since_s = now_s
        lease.request = None

    def take(self, robot_id: str, client_id: str, now_s: float) -> TakeOutcome:
        """ "Take control": granted when free, held by the caller, or under ``immediate``."""
        self.heartbeat(client_id, now_s)
        lease = self._lease(robot_id)
        holder = self.holder(robot_id)
        if holder is None or holder.client_id == client_id:
            self._grant(lease, client_id, now_s)
            return TakeOutcome.GRANTED
        if self.config.policy is TakePolicy.IMMEDIATE:
            self._grant(lease, client_id, now_s)
            return TakeOutcome.GRANTED
        if lease.request is None or lease.request.client_id != client_id:
            lease.request = TakeRequest(client_id, now_s)
        return TakeOutcome.ASKED

    def answer(self, robot_id: str, client_id: str, grant: bool, now_s: float) -> None:
        """The holder's answer to a pending request (policy ``ask``)."""
        self.require(robot_id, client_id, "answer a take-control request")
        lease = self._lease(robot_id)
        if lease.request is None:
            raise LeaseError("nobody asked for control")
        if grant and lease.request.client_id in self.clients:
            self._grant(lease, lease.request.client_id, now_s)
        else:
            lease.request = None

    def release(self, robot_id: str, client_id: str) -> None:
        """The holder gives the lease up (a watcher's release is refused)."""
        self.require(robot_id, client_id, "release control")
        self.leases[robot_id] = RobotLease()

    def end(self, robot_id: str) -> str | None:
        """End the lease whoever holds it (a watcher's e-stop); the former holder's name."""
        holder = self.holder(robot_id)
        self.leases[robot_id] = RobotLease()
        return holder.name if holder else None

    def require(self, robot_id: str, client_id: str | None, what: str = "command") -> str:
        """The name a command is sent under, if ``client_id`` may command ``robot_id``:
        anyone while the lease is free, only the holder while held; :class:`NotHolder`
        names the holder otherwise."""
        holder = self.holder(robot_id)
        caller = self.clients.get(client_id or "")
        if holder is None:
            return caller.name if caller else ""
        if caller is not None and caller.client_id == holder.client_id:
            return caller.name
        raise NotHolder(
            f"cannot {what}: {holder.name!r} has control of {robot_id!r}; take control first"
        )

    def excuse(self, stall_s: float) -> None:
        """The server itself was stalled ``stall_s`` (its heartbeat handling with it): that
        time is not counted as any client's silence."""
        for client in self.clients.values():
            client.last_seen_s += stall_s
        for lease in self.leases.values():
            if lease.request is not None:
                lease.request.asked_s += stall_s

    def expire(self, now_s: float) -> list[Lost]:
        """End the leases whose holder has been silent longer than ``timeout_s``, grant
        unanswered requests after ``ask_timeout_s``, and forget long-silent clients."""
        lost: list[Lost] = []
        for robot_id, lease in self.leases.items():
            holder = self.holder(robot_id)
            if lease.holder is not None and holder is None:
                self.leases[robot_id] = RobotLease()
                continue
            if holder is not None and now_s - holder.last_seen_s > self.config.timeout_s:
                lost.append(Lost(robot_id, holder.name, now_s - holder.last_seen_s))
                self.leases[robot_id] = RobotLease()
                continue
            request = lease.request
            if request is not None and request.client_id not in self.clients:
                lease.request = None
            elif request is not None and now_s - request.asked_s > self.config.ask_timeout_s:
                self._grant(lease, request.client_id, now_s)
        forget_s = max(60.0, 10 * self.config.timeout_s)
        for client_id, client in list(self.clients.items()):
            if now_s - client.last_seen_s > forget_s:
                del self.clients[client_id]
        return lost
