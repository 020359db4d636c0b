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

import zenoh

from bus.errors import TransportError
from bus.keyexpr import check_key
from bus.keys import PRIORITIES
from bus.rig_config import LivelinessSettings, RigConfig, ZenohSettings
from bus.transport import Callback, LivelinessCallback, LivelinessToken, Publisher, Subscription, Transport, log, safe_call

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


def endpoints(settings: ZenohSettings, *, mode: str | None = None) -> tuple[list[str], list[str], bool]:
    """``(listen, connect, listen_must_succeed)`` of the scheme in :class:`ZenohSettings` for ``mode``."""
    mode = mode or settings.mode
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
                 security=None) -> zenoh.Config:
    """The ``zenoh.Config`` for these settings (a ``config_file`` is loaded as is); ``security``, a
    :class:`bus.zenoh_security.SecurityPlan`, adds authentication and access control last."""
    config = _build_config(settings, liveliness, mode=mode, base_dir=base_dir)
    if security is not None:
        _insert(config, security.apply(config))
    return config


def _insert(config: zenoh.Config, values: dict) -> None:
    for key, value in values.items():
        try:
            config.insert_json5(key, json.dumps(value))
        except Exception as exc:
            raise TransportError(f"zenoh config {key}={value!r} rejected: {exc}") from None


def _build_config(settings: ZenohSettings, liveliness: LivelinessSettings, *, mode: str | None = None, base_dir=None) -> zenoh.Config:
    if settings.config_file is not None:
        path = settings.config_file
        if base_dir is not None and not path.is_absolute():
            path = base_dir / path
        try:
            return zenoh.Config.from_file(str(path))
        except Exception as exc:  # zenoh raises its own ZError
            raise TransportError(f"zenoh.config_file {path}: {exc}") from None
    mode = mode or settings.mode
    listen, connect, must_listen = endpoints(settings, mode=mode)
    lease_ms = int(round(liveliness.lease_s * 1000))
    retry_ms = int(round(settings.connect_retry_max_s * 1000))
    values = {
        "mode": mode,
        "listen/endpoints": listen,
        "listen/exit_on_failure": must_listen,
        "listen/timeout_ms": 0,
        "connect/endpoints": connect,
        "connect/exit_on_failure": False,
        "connect/timeout_ms": -1,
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
    def __init__(self, transport: "ZenohTransport", zobj) -> None:
        self._transport = transport
        self._zobj = zobj
        self._closed = False
        with transport._lock:
            transport._handles.add(self)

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


class _ZToken(_Handle, LivelinessToken):
    def __init__(self, transport, zobj, key: str) -> None:
        self.key = key
        super().__init__(transport, zobj)


class _ZPublisher(_Handle, Publisher):
    def __init__(self, transport, zobj, key: str, reliable: bool) -> None:
        self.key = key
        self.reliable = reliable
        super().__init__(transport, zobj)

    def put(self, payload: bytes) -> None:
        if self._closed:
            raise TransportError(f"publisher on {self.key!r} is closed")
        self._zobj.put(_payload(self.key, payload))


def _payload(key: str, payload) -> bytes:
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise TransportError(f"payload on {key!r} must be bytes; got {type(payload).__name__}")
    return bytes(payload)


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

    def __init__(self, session) -> None:
        self._session = session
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
            try:
                self._session.put(key, payload, **options)
            except Exception:  # noqa: BLE001 - the session may be closing; a lost event is logged
                log.debug("bus: put on %s failed", key, exc_info=True)

    def close(self) -> None:
        self._queue.put(_CLOSE)
        self._thread.join(self.FLUSH_TIMEOUT_S)


class ZenohTransport(Transport):
    """A Zenoh session as a :class:`Transport`.

    ``settings``/``liveliness`` default to the rig defaults (peer on loopback, port 7447, lease 1 s);
    ``mode`` overrides ``settings.mode`` (``sdc router`` passes ``"router"``).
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
        self.mode: str = mode or self.settings.mode
        config = build_config(self.settings, liveliness or LivelinessSettings(), mode=self.mode, base_dir=base_dir, security=security)
        self._lock = threading.Lock()
        self._handles: set[_Handle] = set()
        self._closed = False
        try:
            self.session = zenoh.open(config)
        except Exception as exc:
            listen, connect, _ = endpoints(self.settings, mode=self.mode)
            raise TransportError(f"cannot open a Zenoh {self.mode} (listen {listen}, connect {connect}): {exc}") from None
        self._sender = _Sender(self.session)

    @classmethod
    def from_rig(cls, rig: RigConfig, *, mode: str | None = None, role: str = "tool") -> "ZenohTransport":
        """A transport with the rig's ``zenoh``, ``liveliness`` and ``security`` settings, as a process of
        ``role`` (its identity and rights when ``security.auth`` is on; ``tool`` may only read)."""
        from bus.zenoh_security import security_plan

        base = rig.source.parent if rig.source is not None else None
        security = security_plan(rig, role=role, mode=mode or rig.zenoh.mode)
        return cls(rig.zenoh, rig.liveliness, mode=mode, base_dir=base, security=security)

    @property
    def zid(self) -> str:
        """This session's Zenoh id."""
        return str(self.session.zid())

    def _check_open(self) -> None:
        if self._closed:
            raise TransportError("transport is closed")

    def publish(self, key: str, payload: bytes, *, reliable: bool = True) -> None:
        self._check_open()
        self._sender.put(check_key(key), _payload(key, payload),
                         {"congestion_control": _congestion(reliable), "priority": zenoh.Priority.DATA_HIGH})

    def declare_publisher(self, key: str, *, reliable: bool, express: bool = False, priority: str = "data") -> Publisher:
        self._check_open()
        zpub = self.session.declare_publisher(check_key(key), congestion_control=_congestion(reliable), express=bool(express),
                                              priority=_priority(priority))
        return _ZPublisher(self, zpub, key, bool(reliable))

    def subscribe(self, key_expr: str, callback: Callback) -> Subscription:
        self._check_open()

        def on_sample(sample) -> None:
            safe_call(callback, str(sample.key_expr), sample.payload.to_bytes())

        return _ZSubscription(self, self.session.declare_subscriber(check_key(key_expr, wildcards=True), on_sample))

    def declare_liveliness(self, key: str) -> LivelinessToken:
        self._check_open()
        return _ZToken(self, self.session.liveliness().declare_token(check_key(key)), key)

    def watch_liveliness(self, key_expr: str, on_change: LivelinessCallback) -> Subscription:
        self._check_open()

        def on_sample(sample) -> None:
            safe_call(on_change, str(sample.key_expr), sample.kind == zenoh.SampleKind.PUT)

        zsub = self.session.liveliness().declare_subscriber(check_key(key_expr, wildcards=True), on_sample, history=True)
        return _ZSubscription(self, zsub)

    def close(self) -> None:
        with self._lock:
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
