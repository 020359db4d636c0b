"""A userspace TCP relay: the one way every Zenoh link of a host leaves its network namespace.

    python relay.py FRONT_HOST:PORT=TARGET_HOST:PORT [...]      # then JSON commands on stdin, one a line:
    {"delay_ms": 5, "jitter_ms": 1, "loss": 0.01, "rto_ms": 200}  # per direction of every connection
    {"down": true} / {"down": false}                              # the cable pulled / plugged back in

``tc netem`` is missing from this kernel (no sch_netem), so the fault suite emulates the link here.
What each fault means on a TCP link, and how it is emulated honestly:

- **delay +- jitter**: every chunk read from one side is written to the other ``delay +- U(jitter)``
  later, never before the chunk ahead of it (TCP delivers in order: jitter cannot reorder a stream).
- **loss p**: a lost TCP segment is retransmitted, not dropped: with probability ``p`` a chunk (at
  100 Hz, one small message is one segment) is held for a retransmission timeout, ``rto_ms``
  (200 ms: Linux's minimum RTO, what a tail loss on a sparse stream costs; fast retransmit after
  three duplicate ACKs would be quicker on a dense one), and everything behind it waits with it
  (head-of-line blocking). Nothing is ever lost for good, as on a real TCP link.
- **down**: nothing crosses, in either direction, and nothing more is read from the senders, so their
  socket buffers fill and they feel the back-pressure a dead link gives; what was in flight is
  delivered when the link is back (TCP retransmits it), and so are closes (a FIN crosses no dead link).
  A new connection while down is closed at once (a router answering "no route to host").

Prints ``ready`` once listening and ``ok <command>`` once a command is in effect.
"""

from __future__ import annotations

import asyncio
import json
import random
import sys


class Link:
    def __init__(self) -> None:
        self.delay_s = 0.0
        self.jitter_s = 0.0
        self.loss = 0.0
        self.rto_s = 0.2
        self.up = asyncio.Event()
        self.up.set()
        self.connections: set = set()
        self.rng = random.Random(11)

    def when(self, now: float, previous: float) -> float:
        t = now + max(0.0, self.delay_s + self.rng.uniform(-self.jitter_s, self.jitter_s))
        if self.loss and self.rng.random() < self.loss:
            t = max(t, now + self.rto_s)
        return max(t, previous)


async def _direction(link: Link, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
    loop = asyncio.get_running_loop()
    queue: asyncio.Queue = asyncio.Queue()

    async def read() -> None:
        last = 0.0
        while True:
            await link.up.wait()  # a dead link reads nothing: the sender's buffers fill
            try:
                data = await reader.read(65536)
            except (ConnectionError, OSError):
                data = b""
            last = link.when(loop.time(), last)
            await queue.put((last, data))
            if not data:
                return

    async def write() -> None:
        while True:
            t, data = await queue.get()
            delay = t - loop.time()
            if delay > 0:
                await asyncio.sleep(delay)
            await link.up.wait()
            try:
                if not data:
                    writer.close()
                    return
                writer.write(data)
                await writer.drain()
            except (ConnectionError, OSError):
                return

    await asyncio.gather(read(), write())


async def _serve(link: Link, target: tuple[str, int], client_r, client_w) -> None:
    if not link.up.is_set():
        client_w.close()
        return
    try:
        server_r, server_w = await asyncio.open_connection(*target)
    except OSError:
        client_w.close()
        return
    pair = (client_w, server_w)
    link.connections.add(pair)
    try:
        await asyncio.gather(_direction(link, client_r, server_w), _direction(link, server_r, client_w))
    finally:
        link.connections.discard(pair)
        for w in pair:
            w.close()


def _address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    return host, int(port)


async def main(specs: list[str]) -> None:
    link = Link()
    for spec in specs:
        front, target = spec.split("=")
        host, port = _address(front)
        await asyncio.start_server(lambda r, w, t=_address(target): _serve(link, t, r, w), host, port, reuse_address=True)
    print("ready", flush=True)
    loop = asyncio.get_running_loop()
    stdin = asyncio.StreamReader()
    await loop.connect_read_pipe(lambda: asyncio.StreamReaderProtocol(stdin), sys.stdin)
    while line := await stdin.readline():
        command = json.loads(line)
        link.delay_s = command.get("delay_ms", link.delay_s * 1e3) / 1e3
        link.jitter_s = command.get("jitter_ms", link.jitter_s * 1e3) / 1e3
        link.loss = command.get("loss", link.loss)
        link.rto_s = command.get("rto_ms", link.rto_s * 1e3) / 1e3
        if "down" in command:
            (link.up.clear if command["down"] else link.up.set)()
        print(f"ok {line.strip()} {loop.time():.6f}", flush=True)


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1:]))
