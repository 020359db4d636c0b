"""The child process that runs libmotioncapture (``import motioncapture``) for the tracker backend.

It runs in its own process because ``motioncapture.connect`` holds the GIL while it blocks (measured
here: a Vicon connect to a host with no Vicon stalls every Python thread of the process for > 10 s),
so the bridge's loop and its liveliness would stall with it. Messages to the parent, over a pipe:

- ``("connected",)`` once ``connect`` returned;
- ``("frame", t_ns, (x, y, z), (qx, qy, qz, qw))`` for each frame with the body tracked (m, unit quaternion);
- ``("missing", t_ns)`` for each frame without the body (occluded, or not in the tracker's list);
- ``("error", message)`` if ``connect`` or a frame raised; the worker then exits.
"""

from __future__ import annotations

import ctypes
import math
import os
import signal
import time


def _die_with_parent() -> None:
    """Linux: SIGKILL this process when the parent dies (even by kill -9)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def run(kind: str, options: dict, rigid_body: str, conn, parent: int) -> None:
    """Connect to the tracker and stream frames of ``rigid_body`` into ``conn`` until the pipe closes.

    ``parent`` is the bridge's pid: if it died before this process armed its death signal, exit.
    """
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when this process stops
    if os.getppid() != parent:
        return
    try:
        import motioncapture

        mc = motioncapture.connect(kind, {k: str(v) for k, v in options.items()})
        conn.send(("connected",))
        while os.getppid() == parent:
            mc.waitForNextFrame()
            t_ns = time.time_ns()
            body = mc.rigidBodies.get(rigid_body)
            if body is None:
                conn.send(("missing", t_ns))
                continue
            pos = tuple(float(v) for v in body.position)
            rot = body.rotation
            quat = (float(rot.x), float(rot.y), float(rot.z), float(rot.w))
            norm = math.sqrt(sum(v * v for v in quat))
            if not all(math.isfinite(v) for v in pos + quat) or norm < 0.5:
                conn.send(("missing", t_ns))  # some SDKs report a lost body as NaN or a zero pose
                continue
            conn.send(("frame", t_ns, pos, tuple(v / norm for v in quat)))
    except (BrokenPipeError, EOFError, OSError):
        return
    except Exception as exc:  # noqa: BLE001 - report anything libmotioncapture raises
        try:
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        except OSError:
            pass
