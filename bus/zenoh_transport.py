"""Zenoh implementation of :class:`bus.transport.Transport`.

    with ZenohTransport.from_rig(load_rig_config()) as bus:
        bus.subscribe("sdc/default/robot/state", on_state)

The connection scheme is documented on :class:`bus.rig_config.ZenohSettings` (default: peers on
loopback meeting at one rendezvous port, gossip for the full mesh, multicast off). Delivery:
``reliable=True`` -> ``CongestionControl.BLOCK``, ``False`` -> ``DROP`` (latest-wins), with the
priority and ``express`` of :data:`bus.keys.DELIVERY` (why per key: there). A one-shot
:meth:`ZenohTransport.publish` (events, trial control) is handed to one sender thread per transport
(in order), so a BLOCK put that waits for a dead link never stalls the caller's loop. Liveliness uses Zenoh liveliness tokens; a subscriber with history reports
the tokens already alive. The lease (``liveliness.lease_s``) bounds how long a hung process stays
"alive"; a killed process's sockets close at once, so its tokens go away within milliseconds.
"""

from __future__ import annotations

import json
import queue
import threading
import time
import zlib

import zenoh

from bus.errors import TransportError
from bus.keyexpr import check_key
from bus.keys import PRIORITIES
from bus.rate_limited_log import RateLimitedLog
from bus.rig_config import LivelinessSettings, RigConfig, ZenohSettings
from bus.transport import Callback, LivelinessCallback, LivelinessToken, Publisher, Subscription, Transport, log, safe_call

rate_limited = RateLimitedLog(log)

KEEP_ALIVE_PER_LEASE = 4
"""Keep-alive messages sent per lease period."""
QUEUE_BATCHES = {"real_time": 8, "interactive_high": 8}
"""Batches per link in these priorities' transmission queues (Zenoh's default is 2): an ``express``
message takes a batch of its own, so 2 made a burst of commands drop on a busy machine."""
WAIT_BEFORE_CLOSE_FRACTION_OF_LEASE = 1.0
"""A BLOCK put waits at most this share of the lease for room in a link's queue, then Zenoh closes
that link (default 5 s: longer than the lease that declares the peer gone anyway)."""


def loopback(port: int) -> str:
    """``tcp/127.0.0.1:<port>``."""
    return f"tcp/127.0.0.1:{port}"


def effective_mode(settings: ZenohSettings, mode: str | None = None) -> str:
    """The Zenoh mode this process runs in: ``mode`` (``sdc router`` passes ``"router"``), else the
    setting, except that a peer given a ``router`` joins as its client.

    Why: since Zenoh 1.10 a router relays nothing between two peers connected to it (its
    ``peers_failover_brokering`` is deprecated and has no effect; upstream's own test of it is
    ignored, eclipse-zenoh/zenoh#2224): peers must reach each other directly, through the endpoints
    gossip tells them. A peer listening only on loopback on another host cannot be reached, so the
    README's router recipe carried liveliness tokens but no data (issue 11). A router relays
    everything for its clients.
    """
    mode = mode or settings.mode
    if mode == "peer" and settings.router:
        return "client"
    return mode


def endpoints(settings: ZenohSettings, *, mode: str | None = None) -> tuple[list[str], list[str], bool]:
    """``(listen, connect, listen_must_succeed)`` of the scheme in :class:`ZenohSettings` for ``mode``."""
    mode = effective_mode(settings, mode)
    rendezvous = loopback(settings.port)
    if mode == "router":
        listen = settings.listen if settings.listen is not None else [rendezvous]
        connect = settings.connect if settings.connect is not None else ([settings.router] if settings.router else [])
        return listen, connect, True
    if settings.router:
        default_connect = [settings.router]
        default_listen = [loopback(0)] if mode == "peer" else []
    else:
        default_connect = [rendezvous]
        default_listen = [rendezvous, loopback(0)] if mode == "peer" else []
    listen = settings.listen if settings.listen is not None else default_listen
    connect = settings.connect if settings.connect is not None else default_connect
    return listen, connect, False


def build_config(settings: ZenohSettings, liveliness: LivelinessSettings, *, mode: str | None = None, base_dir=None,
                 security=None, warn: bool = True) -> zenoh.Config:
    """The ``zenoh.Config`` for these settings (see :func:`_build_config`); ``security``, a
    :class:`bus.zenoh_security.SecurityPlan`, adds authentication and access control last."""
    config = _build_config(settings, liveliness, mode=mode, base_dir=base_dir, warn=warn)
    if security is not None:
        _insert(config, security.apply(config))
    return config


def _insert(config: zenoh.Config, values: dict) -> None:
    for key, value in values.items():
        try:
            config.insert_json5(key, json.dumps(value))
        except Exception as exc:
            raise TransportError(f"zenoh config {key}={value!r} rejected: {exc}") from None


def _lan_reachability_warning(mode: str, listen: list[str], connect: list[str]) -> str | None:
    """A warning when a peer connects beyond loopback but listens only on loopback (None: fine)."""
    def on_loopback(endpoint: str) -> bool:
        host = endpoint.split("/", 1)[-1].rsplit(":", 1)[0].strip("[]")
        return host.startswith("127.") or host in ("localhost", "::1")

    if mode == "peer" and any(not on_loopback(e) for e in connect) and all(on_loopback(e) for e in listen):
        return (f"this peer connects to {', '.join(e for e in connect if not on_loopback(e))} but listens only on "
                f"{', '.join(listen) or 'nothing'}: peers on other hosts cannot reach it, and nothing relays between "
                "peers (a router relays only for clients): give --listen tcp/<this host's LAN address>:<port>, or use "
                "--router tcp/<router>:7447 to join a router as its client")
    return None


def _merge_endpoints(config: zenoh.Config, settings: ZenohSettings, path) -> None:
    """Put the endpoints given in the rig file or on the command line into a loaded ``config_file``."""
    given = {"listen/endpoints": settings.listen, "connect/endpoints": settings.connect if settings.connect is not None
             else ([settings.router] if settings.router else None)}
    for key, value in given.items():
        if value is None:
            continue
        try:
            config.insert_json5(key, json.dumps(value))
        except Exception as exc:
            raise TransportError(f"zenoh.config_file {path}: {key}={value!r} (from --listen/--connect or the rig file) "
                                 f"rejected: {exc}") from None
        log.info("bus: zenoh.config_file %s: %s replaced by %s (from --listen/--connect or the rig file)", path, key, value)


def _build_config(settings: ZenohSettings, liveliness: LivelinessSettings, *, mode: str | None = None, base_dir=None,
                  warn: bool = True) -> zenoh.Config:
    """The ``zenoh.Config`` for these settings, before security.

    A ``config_file`` is loaded as the base; endpoints given as well (``listen``, ``connect`` or
    ``router``, from the rig file or ``--listen``/``--connect``) replace the file's, and the log says
    so (they were silently dropped before, issue 11). Everything else stays as the file says.
    """
    if settings.config_file is not None:
        path = settings.config_file
        if base_dir is not None and not path.is_absolute():
            path = base_dir / path
        try:
            config = zenoh.Config.from_file(str(path))
        except Exception as exc:  # zenoh raises its own ZError
            raise TransportError(f"zenoh.config_file {path}: {exc}") from None
        _merge_endpoints(config, settings, path)
        return config
    mode = effective_mode(settings, mode)
    listen, connect, must_listen = endpoints(settings, mode=mode)
    warning = _lan_reachability_warning(mode, listen, connect) if warn else None
    if warning:
        log.warning("bus: %s", warning)
    lease_ms = int(round(liveliness.lease_s * 1000))
    retry_ms = int(round(settings.connect_retry_max_s * 1000))
    values = {
        "mode": mode,
        "listen/endpoints": listen,
        "listen/exit_on_failure": must_listen,
        "listen/timeout_ms": 0,
        "connect/endpoints": connect,
        "connect/exit_on_failure": False,
        # a client cannot open without a router: bounded, so a wrong address is an error, not a hang
        "connect/timeout_ms": int(round(settings.client_connect_timeout_s * 1000)) if mode == "client" else -1,
        "connect/retry": {"period_init_ms": min(100, retry_ms), "period_max_ms": retry_ms, "period_increase_factor": 2},
        "scouting/multicast/enabled": settings.multicast_scouting,
        "scouting/gossip/enabled": settings.gossip,
        "scouting/delay": 0,
        "transport/link/tx/lease": lease_ms,
        "transport/link/tx/keep_alive": KEEP_ALIVE_PER_LEASE,
        "transport/link/tx/queue/congestion_control/block/wait_before_close": int(lease_ms * 1000 * WAIT_BEFORE_CLOSE_FRACTION_OF_LEASE),
        **{f"transport/link/tx/queue/size/{priority}": n for priority, n in QUEUE_BATCHES.items()},
    }
    config = zenoh.Config()
    _insert(config, values)
    return config


class _Handle:
    """Something declared on the session: ``declare(session)`` makes its Zenoh object, again after a rebuild."""

    def __init__(self, transport: "ZenohTransport", declare) -> None:
        self._transport = transport
        self._declare = declare
        self._closed = False
        with transport._lock:
            self._zobj = declare(transport.session)
            transport._handles.add(self)

    def _redeclare(self, session) -> None:
        self._zobj = self._declare(session)

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        with self._transport._lock:
            self._transport._handles.discard(self)
            try:
                self._zobj.undeclare()
            except Exception:  # already gone with its session
                pass


class _ZSubscription(_Handle, Subscription):
    pass


class _ZWatch(_Handle, Subscription):
    """A liveliness watch that stays true across a rebuild: the new session's history re-reports the
    live tokens (not reported twice); those it does not re-report within ``grace_s`` are reported gone."""

    def __init__(self, transport, declare_with, on_change) -> None:
        self.alive: set[str] = set()
        self._unconfirmed: set[str] = set()
        self._on_change = on_change
        self._guard = threading.Lock()
        super().__init__(transport, declare_with(self._changed))

    def _changed(self, key: str, alive: bool) -> None:
        with self._guard:
            self._unconfirmed.discard(key)
            if alive == (key in self.alive):
                return  # a token re-reported by a rebuilt session's history, or gone twice
            (self.alive.add if alive else self.alive.discard)(key)
        safe_call(self._on_change, key, alive)

    def expect_history(self, grace_s: float) -> None:
        """A rebuild: every key alive now must be re-reported within ``grace_s`` (s) or is reported gone."""
        with self._guard:
            self._unconfirmed = set(self.alive)
        timer = threading.Timer(grace_s, self._expire)
        timer.daemon = True
        timer.start()

    def _expire(self) -> None:
        with self._guard:
            gone, self._unconfirmed = self._unconfirmed, set()
        for key in sorted(gone):
            self._changed(key, False)


class _ZToken(_Handle, LivelinessToken):
    def __init__(self, transport, declare, key: str) -> None:
        self.key = key
        super().__init__(transport, declare)


class _ZPublisher(_Handle, Publisher):
    def __init__(self, transport, declare, key: str, reliable: bool) -> None:
        self.key = key
        self.reliable = reliable
        self._tag = key_tag(key)
        super().__init__(transport, declare)

    def put(self, payload: bytes) -> None:
        if self._closed:
            raise TransportError(f"publisher on {self.key!r} is closed")
        try:
            self._zobj.put(_payload(self.key, payload), attachment=self._tag)
        except TransportError:
            raise
        except Exception:
            if not self._transport._rebuilding:
                raise
            # the session is being rebuilt: this sample is dropped, as a congested latest-wins one would be


def _payload(key: str, payload) -> bytes:
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise TransportError(f"payload on {key!r} must be bytes; got {type(payload).__name__}")
    return bytes(payload)


def key_tag(key: str) -> bytes:
    """The attachment every put carries: the CRC-32 of its key (4 bytes, big-endian).

    A receiver compares it with the key Zenoh says the sample arrived on: after a reconnect Zenoh
    1.10 can resolve a peer's key-expression ids to the wrong keys (see :class:`ZenohTransport`),
    and a payload of one key is then handed to another key's subscribers, under that other key.
    """
    return zlib.crc32(key.encode()).to_bytes(4, "big")


def _congestion(reliable: bool):
    return zenoh.CongestionControl.BLOCK if reliable else zenoh.CongestionControl.DROP


def _priority(name: str):
    if name not in PRIORITIES:
        raise TransportError(f"unknown priority {name!r}; known: {', '.join(PRIORITIES)}")
    return getattr(zenoh.Priority, name.upper())


_CLOSE = object()


class _Sender:
    """One thread that makes the transport's one-shot puts, in order: a put that waits (BLOCK on a
    full link) stalls only this thread, never the caller. ``close`` sends what is queued first."""

    FLUSH_TIMEOUT_S = 2.0

    def __init__(self, transport: "ZenohTransport") -> None:
        self._transport = transport
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="zenoh-sender", daemon=True)
        self._thread.start()

    def put(self, key: str, payload: bytes, options: dict) -> None:
        self._queue.put((key, payload, options))

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is _CLOSE:
                return
            key, payload, options = item
            for _ in range(3):  # a put that lands in a rebuild is tried again on the new session
                try:
                    self._transport.session.put(key, payload, attachment=key_tag(key), **options)
                    break
                except Exception:  # noqa: BLE001 - the session may be closing or rebuilding
                    if not self._transport._rebuilding:
                        log.debug("bus: put on %s failed", key, exc_info=True)
                        break
                    self._transport._rebuilt.wait(2.0)

    def close(self) -> None:
        self._queue.put(_CLOSE)
        self._thread.join(self.FLUSH_TIMEOUT_S)


REBUILD_MIN_INTERVAL_S = 2.0
"""At most one session rebuild per this many seconds (s)."""
REBUILD_GRACE_LEASES = 2.0
"""A rebuilt session's watches report a token gone only if its history has not re-reported it within this many
leases: the peers that lost this process rebuild at the same time, and one lease proved too short for all
the new links (a live Hubo bridge was once reported lost 1.2 s after the solver's rebuild, interrupting a trial)."""
TOKEN_HANDOVER_S = 0.1
"""A rebuild keeps the old session this long after the new one has declared the tokens (s), so every peer
has the new declaration before the old one's undeclaration reaches it over its other link."""


def _linked(session) -> int:
    """How many peers and routers ``session`` has a transport to."""
    try:
        return len(list(session.info.peers_zid())) + len(list(session.info.routers_zid()))
    except Exception:  # noqa: BLE001 - a closed session
        return 0


class ZenohTransport(Transport):
    """A Zenoh session as a :class:`Transport`.

    ``settings``/``liveliness`` default to the rig defaults (peer on loopback, port 7447, lease 1 s);
    ``mode`` overrides ``settings.mode`` (``sdc router`` passes ``"router"``).

    **Stale key mappings after a reconnect (issue 11), and what this class does about them.** Zenoh
    sends a declared key as a numeric id that the sender maps per connection ("face"). When a link
    is out for about a lease, one side's lease can expire while the other's does not: the expired
    side opens a new transport (a new face, its ids numbered from 1 again) and the other side, still
    holding the old transport with the same peer id, takes the new link into it (Zenoh 1.10's
    ``init_existing_transport_unicast`` -> ``add_link``; the max-links check counts only inbound
    links, so with mutual ``--connect`` it passes). The old face keeps its id table, and a
    re-declared id that maps elsewhere is refused with "Resource N remapped. Remapping unsupported!"
    (``register_expr``): from then on that peer's samples are delivered to the subscribers of
    whatever key the id used to mean, under that key, and the other direction's ids are unknown to
    the new face (those streams stop). Reproduced in tests/integration/test_routing_fault_netns.py.
    Two defences:

    - every put carries :func:`key_tag` as its attachment and every received sample is checked
      against the key it arrived on; a mismatch is dropped (``misrouted`` counts them), never handed
      to the callback;
    - the session is rebuilt (a new Zenoh session, so a new peer id, with every subscription,
      publisher, token and watch declared again) when a transport to a peer id it had lost comes back
      (the side that reconnected cannot know whether the other kept its stale face) and when a
      misrouted sample is seen. The peer then meets a new id: fresh faces on both sides.
      ``rebuilds`` counts them. A liveliness watch reports gone only the tokens the new session does
      not see again within :data:`REBUILD_GRACE_LEASES` leases. Make before break: a connect-only bridge
      session, linked to as many peers as it can reach (at most a lease), declares the tokens first; the old session closes,
      the new one opens and declares everything, and the bridge closes once the new one is linked
      (:data:`TOKEN_HANDOVER_S` after each step). Zenoh counts a token key declared by two sessions
      once, so the other processes see no gap (they saw this process's tokens go and come back, which
      interrupted a trial that needed it, when a link that returned led only to a side tool). A
      sample is never delivered twice: subscriptions live on one session at a time. Where the bridge
      can reach nobody but this process (the single-host default, whose rendezvous port this process
      may hold) the others still see the tokens go and come back.
    """

    def __init__(
        self,
        settings: ZenohSettings | None = None,
        liveliness: LivelinessSettings | None = None,
        *,
        mode: str | None = None,
        base_dir=None,
        security=None,
    ) -> None:
        self.settings: ZenohSettings = settings or ZenohSettings()
        self.mode: str = effective_mode(self.settings, mode)
        self._liveliness = liveliness or LivelinessSettings()
        self._base_dir = base_dir
        self._security = security
        self._lock = threading.RLock()
        self._handles: set[_Handle] = set()
        self._closed = False
        self._rebuilding = False
        self._rebuilt = threading.Event()
        self._rebuild_lock = threading.Lock()
        self._last_rebuild = -1e9
        self._lost_peers: set[str] = set()
        self._bridge_tokens: list = []
        self._closing = False
        self._tags: dict[str, bytes] = {}
        self.misrouted = 0
        """Samples dropped because their key tag did not match the key they arrived on."""
        self.rebuilds = 0
        """Times the Zenoh session was rebuilt (see the class docstring)."""
        self.session = self._open()
        self._sender = _Sender(self)

    def _open(self):
        config = build_config(self.settings, self._liveliness, mode=self.mode, base_dir=self._base_dir, security=self._security)
        try:
            session = zenoh.open(config)
        except Exception as exc:
            listen, connect, _ = endpoints(self.settings, mode=self.mode)
            if effective_mode(self.settings, self.mode) == "client" and "Timeout" in str(exc):
                raise TransportError(
                    f"no Zenoh router answered at {', '.join(connect) or '(no endpoint)'} within "
                    f"{self.settings.client_connect_timeout_s:g} s (zenoh.client_connect_timeout_s): start `sdc router` "
                    "there first, or check the address and port (--router, zenoh.router)") from None
            raise TransportError(f"cannot open a Zenoh {self.mode} (listen {listen}, connect {connect}): {exc}") from None
        self._transport_events = session.info.declare_transport_events_listener(self._on_transport_event)
        return session

    def _bridge(self, token_keys: list[str], count: int):
        """A connect-only session holding ``token_keys`` while the real one is rebuilt (None if it cannot open).

        Connect-only: the old session still holds the listen endpoints (a new session could not bind them
        and would run without its listener). Linked to ``count`` peers at most a lease, then the tokens,
        then :data:`TOKEN_HANDOVER_S` for their declarations to arrive everywhere."""
        settings = self.settings.model_copy(update={"listen": []})
        try:
            bridge = zenoh.open(build_config(settings, self._liveliness, mode=self.mode, base_dir=self._base_dir, security=self._security,
                                             warn=False))  # connect-only on purpose: no reachability warning
        except Exception:  # noqa: BLE001 - the rebuild goes on without one: the others see the tokens go and come back
            log.warning("bus: no bridge session for the rebuild; other processes will see this one's tokens go and come back", exc_info=True)
            return None
        self._wait_linked(bridge, count)
        # kept referenced: zenoh-python undeclares a token its Python object is dropped with
        self._bridge_tokens = [bridge.liveliness().declare_token(key) for key in token_keys]
        time.sleep(TOKEN_HANDOVER_S)
        return bridge

    def _wait_linked(self, session, count: int) -> None:
        """Until ``session`` is linked to ``count`` peers and routers, at most one lease."""
        deadline = time.monotonic() + self._liveliness.lease_s
        while _linked(session) < count and time.monotonic() < deadline:
            time.sleep(0.01)

    def _open_again(self, reason: str):
        """A new session for a rebuild, tried until it opens (a client's router may be away again):
        meanwhile puts are dropped, as on a congested link, and nothing blocks on them."""
        while True:
            try:
                return self._open()
            except TransportError as exc:
                if self._closed or self._closing:
                    raise
                rate_limited.warning("reopen", "bus: rebuilding the Zenoh session (%s): %s; trying again", reason, exc)
                time.sleep(self.settings.connect_retry_max_s)

    @classmethod
    def from_rig(cls, rig: RigConfig, *, mode: str | None = None, role: str = "tool") -> "ZenohTransport":
        """A transport with the rig's ``zenoh``, ``liveliness`` and ``security`` settings, as a process of
        ``role`` (its identity and rights when ``security.auth`` is on; ``tool`` may only read)."""
        from bus.zenoh_security import security_plan

        base = rig.source.parent if rig.source is not None else None
        security = security_plan(rig, role=role, mode=effective_mode(rig.zenoh, mode))
        return cls(rig.zenoh, rig.liveliness, mode=mode, base_dir=base, security=security)

    @property
    def zid(self) -> str:
        """This session's Zenoh id (a new one after each rebuild)."""
        return str(self.session.zid())

    def _check_open(self) -> None:
        if self._closed:
            raise TransportError("transport is closed")

    # -- stale key mappings: detection and rebuild ---------------------------------------------------
    def _on_transport_event(self, event) -> None:
        peer = str(event.transport.zid)
        if event.kind == zenoh.SampleKind.DELETE:
            self._lost_peers.add(peer)
        elif peer in self._lost_peers:
            self._lost_peers.discard(peer)
            self._schedule_rebuild(f"the transport to peer {peer} came back after it was lost")

    def _tag_matches(self, key: str, sample) -> bool:
        attachment = sample.attachment
        if attachment is None:
            return True  # a sender that is not a ZenohTransport (e.g. Zenoh's own tools): nothing to check
        tag = self._tags.get(key)
        if tag is None:
            tag = self._tags[key] = key_tag(key)
        if attachment.to_bytes() == tag:
            return True
        self.misrouted += 1
        rate_limited.warning("misrouted", "bus: dropped a sample that arrived on %s but was published on another key "
                             "(stale Zenoh key mapping after a reconnect); %d so far", key, self.misrouted)
        self._schedule_rebuild(f"a sample for another key arrived on {key}")
        return False

    def _schedule_rebuild(self, reason: str) -> None:
        if self._closed or time.monotonic() - self._last_rebuild < REBUILD_MIN_INTERVAL_S:
            return
        self._last_rebuild = time.monotonic()
        threading.Thread(target=self.rebuild, args=(reason,), name="zenoh-rebuild", daemon=True).start()

    def rebuild(self, reason: str = "asked") -> None:
        """Close the Zenoh session and open a new one (a new peer id), declaring everything again."""
        with self._rebuild_lock:
            if self._closed:
                return
            log.warning("bus: rebuilding the Zenoh session: %s", reason)
            self._rebuilt.clear()
            self._rebuilding = True
            bridge = None
            try:
                with self._lock:
                    handles = list(self._handles)
                    old = self.session
                    linked_before = _linked(old)
                    keys = [h.key for h in handles if isinstance(h, _ZToken)]
                    _, connect, _ = endpoints(self.settings, mode=self.mode)
                    # the bridge connects out only: peers that linked in (tools that do not listen) it cannot reach
                    reachable = min(linked_before, max(1, len(connect)))
                    bridge = self._bridge(keys, reachable) if keys else None  # make before break: class docstring
                    try:
                        old.close()
                    except Exception:  # noqa: BLE001 - already closing
                        pass
                    self._lost_peers.clear()
                    self.session = self._open_again(reason)
                    for handle in handles:
                        if isinstance(handle, _ZWatch):
                            handle.expect_history(REBUILD_GRACE_LEASES * self._liveliness.lease_s)
                    for handle in handles:
                        handle._redeclare(self.session)
                if bridge is not None:
                    self._wait_linked(self.session, linked_before)
                    time.sleep(TOKEN_HANDOVER_S)
                self.rebuilds += 1
            except TransportError:
                if not self._closing:
                    raise
                log.info("bus: the transport closed during a rebuild")  # its open was being retried
            finally:
                if bridge is not None:
                    bridge.close()
                    self._bridge_tokens = []
                self._rebuilding = False
                self._rebuilt.set()

    # -- the Transport interface ---------------------------------------------------------------------
    def publish(self, key: str, payload: bytes, *, reliable: bool = True) -> None:
        self._check_open()
        self._sender.put(check_key(key), _payload(key, payload),
                         {"congestion_control": _congestion(reliable), "priority": zenoh.Priority.DATA_HIGH})

    def declare_publisher(self, key: str, *, reliable: bool, express: bool = False, priority: str = "data") -> Publisher:
        self._check_open()
        check_key(key)
        options = {"congestion_control": _congestion(reliable), "express": bool(express), "priority": _priority(priority)}
        return _ZPublisher(self, lambda session: session.declare_publisher(key, **options), key, bool(reliable))

    def subscribe(self, key_expr: str, callback: Callback) -> Subscription:
        self._check_open()
        check_key(key_expr, wildcards=True)

        def on_sample(sample) -> None:
            key = str(sample.key_expr)
            if self._tag_matches(key, sample):
                safe_call(callback, key, sample.payload.to_bytes())

        return _ZSubscription(self, lambda session: session.declare_subscriber(key_expr, on_sample))

    def declare_liveliness(self, key: str) -> LivelinessToken:
        self._check_open()
        check_key(key)
        return _ZToken(self, lambda session: session.liveliness().declare_token(key), key)

    def watch_liveliness(self, key_expr: str, on_change: LivelinessCallback) -> Subscription:
        self._check_open()
        check_key(key_expr, wildcards=True)

        def declare_with(changed):
            def on_sample(sample) -> None:
                changed(str(sample.key_expr), sample.kind == zenoh.SampleKind.PUT)

            return lambda session: session.liveliness().declare_subscriber(key_expr, on_sample, history=True)

        return _ZWatch(self, declare_with, on_change)

    def close(self) -> None:
        self._closing = True  # a rebuild retrying its open gives up (it holds the rebuild lock)
        with self._rebuild_lock, self._lock:  # a rebuild in progress finishes first (its new session is closed here)
            if self._closed:
                return
            self._closed = True
            handles = list(self._handles)
        self._sender.close()
        for handle in handles:
            handle.close()
        try:
            self.session.close()
        except Exception:
            pass

    @property
    def closed(self) -> bool:
        return self._closed
