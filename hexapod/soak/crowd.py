"""The crowd of a soak: actors that use a running demo through its API as visitors would.

Each actor is an asyncio task with its own registered client (so the per-client rate limits
apply to each, not to the crowd as one address): random mode presses, teleop bursts, goals
(mode 5) and their cancels, boxes dropped and removed, an operator who takes the lease,
drives and gives it back, an e-stop now and then, a reset, WebSocket watchers that connect,
watch (measuring how late states arrive) and drop, and a real Chromium page reloaded again
and again. What happens goes into a :class:`Tally` that the soak reads once a minute.

Answers the crowd provokes on purpose — 409 while someone else holds the lease or the e-stop
is latched, 422 for a goal inside an obstacle, 429 from a rate limit — are *refused*, not
errors. Errors are 5xx answers, failed connections, WebSockets closed by the server, page
exceptions and pages that show no state after a reload.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import random
import re
import time
from collections import Counter
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Any

import httpx
import websockets

from hexapod.chromium import HEADLESS_ARGS
from hexapod.client.protocol import KEEPALIVE_EXPIRY_S

log = logging.getLogger(__name__)

__all__ = ["Crowd", "CrowdOptions", "Tally"]

EXPECTED_REFUSALS = frozenset({409, 422, 429})
"""Statuses the crowd provokes on purpose (lease held / e-stop latched, refused goal or box,
rate limit)."""
ERRORS_KEPT = 20
"""How many error messages a tally keeps (all are counted)."""
PAGE_READY_TIMEOUT_S = 60.0
"""How long a reloaded page may take to show a robot state."""


@dataclass
class Tally:
    """What the crowd did and met since the last :meth:`take` (mutated by the tasks of one
    event loop only)."""

    requests: int = 0
    refused: int = 0
    errors: int = 0
    error_messages: list[str] = field(default_factory=list)
    ws_connects: int = 0
    ws_states: int = 0
    ws_lags_s: list[float] = field(default_factory=list)
    reloads: int = 0
    actions: Counter[str] = field(default_factory=Counter)

    def error(self, message: str) -> None:
        self.errors += 1
        if len(self.error_messages) < ERRORS_KEPT:
            self.error_messages.append(message)
        log.warning("soak: %s", message)

    def take(self) -> Tally:
        """This tally's contents, and a fresh start for the next minute."""
        taken = Tally(**vars(self))
        fresh = Tally()
        for name, value in vars(fresh).items():
            setattr(self, name, value)
        return taken


@dataclass
class Member:
    """One registered client of the crowd (registered again when the server forgot it)."""

    name: str
    client_id: str | None = None


@dataclass(frozen=True)
class CrowdOptions:
    base_url: str
    robot_id: str
    token: str | None = None
    watchers: int = 4
    """WebSocket watchers connected at once (each reconnects after it dropped)."""
    browser: bool = True
    """Reload a real Chromium page (needs the ``playwright`` package and /usr/bin/chromium)."""
    browser_3d: bool = False
    """Let the page load the 3D view (software WebGL: heavy on a small machine)."""
    chromium: str = "/usr/bin/chromium"
    seed: int = 0
    pace: float = 1.0
    """Multiplies every pause between actions (smaller: a busier crowd)."""


class Crowd:
    """Runs the actors until :meth:`stop`; every actor survives the failures it meets."""

    def __init__(self, options: CrowdOptions, tally: Tally) -> None:
        self.o = options
        self.tally = tally
        self.rng = random.Random(options.seed)
        self._stop = asyncio.Event()
        self._limits: dict[str, float] = {}
        self._boxes: list[str] = []

    def stop(self) -> None:
        self._stop.set()

    # -- plumbing ---------------------------------------------------------------------------

    def _headers(self, client_id: str | None = None) -> dict[str, str]:
        headers = {}
        if self.o.token:
            headers["Authorization"] = f"Bearer {self.o.token}"
        if client_id:
            headers["X-Client-Id"] = client_id
        return headers

    async def _pause(self, low_s: float, high_s: float) -> bool:
        """Sleep a random while (scaled by ``pace``); False once the crowd is stopping."""
        delay = self.rng.uniform(low_s, high_s) * self.o.pace
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(self._stop.wait(), delay)
        return not self._stop.is_set()

    async def _call(
        self,
        http: httpx.AsyncClient,
        method: str,
        path: str,
        body: object = None,
        member: Member | None = None,
        action: str = "",
    ) -> httpx.Response | None:
        """One request, tallied; None when it did not get an answer. A client the server
        forgot (silent for a minute: 404) registers again and the request is sent again."""
        self.tally.requests += 1
        if action:
            self.tally.actions[action] += 1
        for attempt in range(2):
            client_id = None if member is None else member.client_id
            try:
                response = await http.request(
                    method, path, json=body, headers=self._headers(client_id), timeout=10.0
                )
            except httpx.HTTPError as exc:
                self.tally.error(f"{method} {path}: {type(exc).__name__}: {exc}")
                return None
            forgotten = response.status_code == 404 and "unknown client" in response.text
            if not (forgotten and member is not None and attempt == 0):
                break
            await self._register(http, member)
        if response.status_code >= 500:
            self.tally.error(f"{method} {path}: {response.status_code} {response.text[:200]}")
        elif response.status_code in EXPECTED_REFUSALS:
            self.tally.refused += 1
        elif response.status_code >= 400:
            self.tally.error(f"{method} {path}: {response.status_code} {response.text[:200]}")
        return response

    async def _register(self, http: httpx.AsyncClient, member: Member) -> Member:
        response = await self._call(http, "POST", "/api/clients", {"name": member.name})
        if response is not None and response.status_code == 200:
            member.client_id = str(response.json()["client_id"])
        return member

    async def _member(self, http: httpx.AsyncClient, name: str) -> Member:
        return await self._register(http, Member(name))

    def _robot(self, tail: str) -> str:
        return f"/api/robots/{self.o.robot_id}/{tail}"

    # -- running ----------------------------------------------------------------------------

    async def run(self) -> None:
        async with httpx.AsyncClient(
            base_url=self.o.base_url, limits=httpx.Limits(keepalive_expiry=KEEPALIVE_EXPIRY_S)
        ) as http:
            info = await self._call(http, "GET", "/api/info")
            if info is not None and info.status_code == 200:
                self._limits = dict(info.json().get("limits", {}))
            actors: list[Callable[[httpx.AsyncClient], Awaitable[None]]] = [
                self._mode_presser,
                self._teleop_bursts,
                self._goals,
                self._boxes_actor,
                self._operator,
                self._estop,
                self._resetter,
            ]
            tasks = [asyncio.create_task(self._guard(a.__name__, a, http)) for a in actors]
            tasks += [
                asyncio.create_task(self._guard(f"watcher {i}", self._watcher, i))
                for i in range(self.o.watchers)
            ]
            if self.o.browser:
                tasks.append(asyncio.create_task(self._guard("browser", self._browser)))
            await self._stop.wait()
            await asyncio.gather(*tasks)

    async def _guard(self, name: str, actor: Callable[..., Awaitable[None]], *args: Any) -> None:
        """Run an actor; a bug in the crowd itself is an error of the soak, logged once, and
        the actor starts again."""
        while not self._stop.is_set():
            try:
                await actor(*args)
                return
            except Exception as exc:  # the soak must outlive its own actors
                log.exception("soak actor %s failed", name)
                self.tally.error(f"soak actor {name} failed: {type(exc).__name__}: {exc}")
                if not await self._pause(1.0, 2.0):
                    return

    async def _mode_presser(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak mode presser")
        while await self._pause(3.0, 10.0):
            mode = self.rng.choice([1, 1, 2, 3, 4, 5, 6])
            await self._call(http, "POST", self._robot("mode"), {"mode": mode}, me, "mode")

    def _random_twist(self) -> dict[str, float]:
        f = self._limits.get("max_forward_m_s", 0.1)
        s = self._limits.get("max_sideways_m_s", 0.05)
        w = self._limits.get("max_yaw_rate_rad_s", 0.3)
        return {
            "forward_m_s": round(self.rng.uniform(-f, f), 3),
            "sideways_m_s": round(self.rng.uniform(-s, s), 3),
            "yaw_rate_rad_s": round(self.rng.uniform(-w, w), 3),
            "ttl_s": 0.5,
        }

    async def _drive(self, http: httpx.AsyncClient, me: Member, seconds: float) -> None:
        """Teleop at the page's 10 Hz for ``seconds``."""
        twist = self._random_twist()
        end = time.monotonic() + seconds
        while time.monotonic() < end and not self._stop.is_set():
            await self._call(http, "POST", self._robot("teleop"), twist, me, "teleop")
            await asyncio.sleep(0.1)

    async def _teleop_bursts(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak driver")
        while await self._pause(5.0, 15.0):
            await self._drive(http, me, self.rng.uniform(1.0, 3.0))

    async def _goals(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak planner")
        while await self._pause(15.0, 30.0):
            goal = {"x_m": round(self.rng.uniform(-1.5, 1.5), 2)}
            goal["y_m"] = round(self.rng.uniform(-1.5, 1.5), 2)
            await self._call(http, "POST", self._robot("goal"), goal, me, "goal")
            await self._call(http, "POST", self._robot("mode"), {"mode": 5}, me, "mode")
            if self.rng.random() < 0.3 and await self._pause(5.0, 10.0):
                await self._call(http, "DELETE", self._robot("goal"), None, me, "goal cancel")

    async def _boxes_actor(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak box dropper")
        while await self._pause(10.0, 30.0):
            if len(self._boxes) >= 3 or (self._boxes and self.rng.random() < 0.4):
                name = self._boxes.pop(0)
                path = self._robot(f"sim/boxes/{name}")
                await self._call(http, "DELETE", path, None, me, "box remove")
                continue
            x, y = self.rng.uniform(0.6, 2.0), self.rng.uniform(-1.5, 1.5)
            if self.rng.random() < 0.5:
                x = -x
            body = {"x_m": round(x, 2), "y_m": round(y, 2), "size_m": 0.25, "height_m": 0.25}
            response = await self._call(http, "POST", self._robot("sim/boxes"), body, me, "box")
            if response is not None and response.status_code == 200:
                self._boxes.append(str(response.json()["name"]))

    async def _operator(self, http: httpx.AsyncClient) -> None:
        """Takes the lease, drives with the heartbeat going, and gives it back."""
        me = await self._member(http, "soak operator")
        while await self._pause(45.0, 90.0):
            taken = await self._call(http, "POST", self._robot("lease"), None, me, "take lease")
            if taken is None or taken.status_code != 200:
                continue
            end = time.monotonic() + self.rng.uniform(8.0, 15.0)
            while time.monotonic() < end and not self._stop.is_set():
                await self._call(http, "POST", "/api/clients/me/heartbeat", None, me)
                await self._drive(http, me, 0.5)
            await self._call(http, "DELETE", self._robot("lease"), None, me, "give lease")

    async def _estop(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak e-stop")
        while await self._pause(120.0, 240.0):
            await self._call(http, "POST", self._robot("estop"), None, me, "estop")
            if not await self._pause(1.0, 3.0):
                break
            await self._call(http, "POST", self._robot("estop/release"), None, me, "release")
        # never leave the robot latched
        await self._call(http, "POST", self._robot("estop/release"), None, me, "release")

    async def _resetter(self, http: httpx.AsyncClient) -> None:
        me = await self._member(http, "soak reset")
        while await self._pause(240.0, 420.0):
            await self._call(http, "POST", self._robot("reset"), None, me, "reset")

    # -- watchers ---------------------------------------------------------------------------

    def _ws_url(self) -> str:
        url = self.o.base_url.replace("http://", "ws://").replace("https://", "wss://")
        url += self._robot("ws")
        return url + (f"?token={self.o.token}" if self.o.token else "")

    async def _watcher(self, index: int) -> None:
        """Connect, watch for a while (acking like the page, or not at all), drop, again."""
        acks = index % 2 == 0
        while not self._stop.is_set():
            dwell_s = self.rng.uniform(5.0, 60.0) * self.o.pace
            self.tally.ws_connects += 1
            self.tally.actions["ws connect"] += 1
            try:
                async with websockets.connect(self._ws_url(), open_timeout=10) as ws:
                    await self._watch(ws, dwell_s, acks)
                    if self.rng.random() < 0.3:
                        ws.transport.abort()  # a phone that walks out of the Wi-Fi
            except websockets.ConnectionClosedOK:
                if not self._stop.is_set():
                    self.tally.error(f"watcher {index}: the server closed the WebSocket")
            except (OSError, websockets.WebSocketException, TimeoutError) as exc:
                self.tally.error(f"watcher {index}: {type(exc).__name__}: {exc}")
            if not await self._pause(0.5, 5.0):
                return

    async def _watch(self, ws: Any, dwell_s: float, acks: bool) -> None:
        end = time.monotonic() + dwell_s
        states = 0
        last_ping = 0.0
        while not self._stop.is_set():
            left = end - time.monotonic()
            if left <= 0:
                return
            try:
                raw = await asyncio.wait_for(ws.recv(), min(left, 1.0))
            except TimeoutError:
                continue
            frame = json.loads(raw)
            if frame.get("type") != "state":
                continue
            states += 1
            self.tally.ws_states += 1
            published = frame.get("published_s")
            if isinstance(published, float | int):
                self.tally.ws_lags_s.append(time.time() - float(published))
            if acks and states % 5 == 0:
                await ws.send(json.dumps({"type": "ack", "n": states}))
            if time.monotonic() - last_ping > 2.0:
                last_ping = time.monotonic()
                await ws.send(json.dumps({"type": "ping", "t": time.time()}))

    # -- the browser ------------------------------------------------------------------------

    async def _browser(self) -> None:
        from playwright.async_api import async_playwright

        args = list(HEADLESS_ARGS)
        url = self.o.base_url + "/" + (f"?token={self.o.token}" if self.o.token else "")
        async with async_playwright() as playwright:
            browser = await playwright.chromium.launch(executable_path=self.o.chromium, args=args)
            try:
                context = await browser.new_context(viewport={"width": 1280, "height": 800})
                if not self.o.browser_3d:
                    port = self.o.base_url.rsplit(":", 1)[-1]
                    # A regex (matched in Playwright's driver), not a Python predicate that
                    # every request of the page would wait on.
                    other_ports = re.compile(rf"^(?!https?://[^/]*:{port}/)")
                    await context.route(other_ports, lambda route: route.abort())
                page = await context.new_page()
                page.on("pageerror", lambda exc: self.tally.error(f"page exception: {exc}"))
                await page.goto(url)
                while True:
                    await self._page_ready(page)
                    if not await self._pause(20.0, 60.0):
                        return
                    self.tally.reloads += 1
                    self.tally.actions["page reload"] += 1
                    await page.reload()
            finally:
                await browser.close()

    async def _page_ready(self, page: Any) -> None:
        try:
            await page.wait_for_function(
                "() => window.hexapod && window.hexapod.state !== null",
                timeout=PAGE_READY_TIMEOUT_S * 1000,
                polling=250,
            )
        except Exception as exc:  # playwright's TimeoutError, or a page torn down
            self.tally.error(f"page showed no robot state {PAGE_READY_TIMEOUT_S:.0f} s: {exc}")
