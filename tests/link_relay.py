"""A userspace TCP relay between two rig processes, to break and restore their link without root.

    relay = LinkRelay(target_port=peer_port).start()    # listen on relay.port, forward to 127.0.0.1:peer_port
    relay.blackhole()    # forward nothing either way, close nothing: a cable pulled (Zenoh's lease notices)
    relay.restore()      # forward again; connections opened meanwhile were held, not refused
    relay.close()

A blackholed link keeps its sockets open and stops reading them, so a sender's kernel buffers fill
and then its Zenoh queue, as on a real dead link; no FIN or RST tells either side. On restore the
relay drops the connections that lived through the outage (their bytes are stale: a real link that
came back would have had its TCP connection time out or reset by then) and carries new ones.
"""

from __future__ import annotations

import select
import socket
import threading


class LinkRelay:
    """Forwards TCP connections from ``127.0.0.1:port`` to ``127.0.0.1:target_port`` (see the module docstring)."""

    def __init__(self, target_port: int, *, port: int = 0) -> None:
        self.target_port = target_port
        self._listener = socket.create_server(("127.0.0.1", port))
        self.port: int = self._listener.getsockname()[1]
        self._lock = threading.Lock()
        self._pairs: list[tuple[socket.socket, socket.socket]] = []
        self._up = threading.Event()
        self._up.set()
        self._closed = False
        self._epoch = 0
        self.connections = 0
        """Connections accepted so far."""

    def start(self) -> "LinkRelay":
        threading.Thread(target=self._accept, name=f"relay-{self.port}", daemon=True).start()
        return self

    def blackhole(self) -> None:
        """Stop forwarding (both ways) without closing anything."""
        with self._lock:
            self._up.clear()
            self._epoch += 1

    def restore(self) -> None:
        """Forward again; connections that lived through the outage are closed (reset)."""
        with self._lock:
            stale, self._pairs = self._pairs, []
            self._up.set()
        for a, b in stale:
            _reset(a)
            _reset(b)

    def _accept(self) -> None:
        while not self._closed:
            try:
                client, _ = self._listener.accept()
            except OSError:
                return
            self._up.wait()
            if self._closed:
                client.close()
                return
            try:
                upstream = socket.create_connection(("127.0.0.1", self.target_port), timeout=1.0)
            except OSError:
                client.close()
                continue
            for s in (client, upstream):
                s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._lock:
                self._pairs.append((client, upstream))
                epoch = self._epoch
            self.connections += 1
            threading.Thread(target=self._pump, args=(client, upstream, epoch), daemon=True).start()

    def _pump(self, a: socket.socket, b: socket.socket, epoch: int) -> None:
        peer = {a: b, b: a}
        try:
            while not self._closed:
                if not self._up.is_set() or self._epoch != epoch:
                    if self._up.wait(0.05) and self._epoch != epoch:
                        return  # restore() resets the connections that lived through an outage
                    continue
                ready, _, _ = select.select([a, b], [], [], 0.05)
                for s in ready:
                    if not self._up.is_set():
                        break
                    data = s.recv(65536)
                    if not data:
                        return
                    peer[s].sendall(data)
        except OSError:
            return
        finally:
            if self._epoch == epoch or self._closed:
                for s in (a, b):
                    _reset(s)

    def close(self) -> None:
        self._closed = True
        self._up.set()
        try:
            self._listener.close()
        except OSError:
            pass
        with self._lock:
            pairs, self._pairs = self._pairs, []
        for a, b in pairs:
            _reset(a)
            _reset(b)

    def __enter__(self) -> "LinkRelay":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()


def _reset(s: socket.socket) -> None:
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
        s.close()
    except OSError:
        pass
