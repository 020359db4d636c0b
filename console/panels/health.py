"""Rig health: stream rates and latencies, which processes are alive, the arm's hold state, alarms."""

from __future__ import annotations

import html
import time

from console.context import ConsoleContext
from console.rig_link import EXPECTED_NODES, STREAMS

EXPECTED_RATE_HZ = {"mocap/hand": 100.0, "robot/state": 100.0, "solver/state": 50.0}
"""Nominal rates (Hz) of the default rig; below half of it a stream is shown as degraded."""


class HealthPanel:
    """An HTML block ``#sdc-health`` (``data-alive`` lists the live processes)."""

    def __init__(self, gui, ctx: ConsoleContext, scene_rate=lambda: 0.0) -> None:
        self.ctx = ctx
        self.scene_rate = scene_rate
        self.block = gui.add_html("")
        self._shown = None

    def refresh(self) -> None:
        content = self._html()
        if content != self._shown:
            self._shown = content
            self.block.content = content

    def _html(self) -> str:
        link = self.ctx.link
        if link is None:
            return '<div id="sdc-health" data-alive="">No rig link (the console runs without a bus).</div>'
        rows = []
        for name in STREAMS:
            s = link.stats[name]
            rate, lat = s.rate_hz(), s.latency_s()
            ok = rate >= 0.5 * EXPECTED_RATE_HZ[name]
            color = "#2b8a3e" if ok else ("#e8590c" if rate > 0 else "#c92a2a")
            lat_text = "-" if lat is None else f"{lat * 1000:.1f} ms"
            rej = f" · {s.rejected} bad" if s.rejected else ""
            rows.append(f"<tr><td>{name}</td><td style='color:{color}'>{rate:.0f} Hz</td><td>{lat_text}{rej}</td></tr>")
        solver = link.solver
        if solver is not None:
            rows.append(f"<tr><td>hand→command</td><td></td><td>{solver.total_s * 1000:.1f} ms</td></tr>")
        rows.append(f"<tr><td>arm redraws</td><td>{self.scene_rate():.0f} Hz</td><td></td></tr>")
        alive = link.alive()
        nodes = []
        for role, name in EXPECTED_NODES:
            up = (role, name) in alive
            nodes.append(f"<span style='color:{'#2b8a3e' if up else '#c92a2a'}'>{'●' if up else '○'} {role}/{name}</span>")
        robot = link.robot
        if robot is None:
            arm = "<span style='color:#c92a2a'>no robot state</span>"
        elif robot.held:
            arm = f"<span style='color:#e8590c'>holding: {html.escape(robot.hold_reason.name.lower())}</span>"
        else:
            arm = "<span style='color:#2b8a3e'>following commands</span>" + (" (clipped)" if robot.clipped else "")
        alarms = list(link.alarms)[-8:]
        now = time.time_ns()
        alarm_rows = "".join(
            f"<li><span style='color:{'#c92a2a' if e.level == 'error' else '#e8590c'}'>{html.escape(e.kind)}</span> "
            f"{html.escape(e.source)}: {html.escape(e.message[:120])} "
            f"<span style='color:#868e96'>({max(now - e.t_ns, 0) / 1e9:.0f} s ago)</span></li>"
            for e in reversed(alarms))
        alive_attr = " ".join(sorted(f"{r}/{n}" for r, n in alive))
        return (
            f'<div id="sdc-health" data-alive="{html.escape(alive_attr)}" style="font-size:0.85em">'
            f"<div>{' &nbsp; '.join(nodes)}</div><div>Arm: {arm}</div>"
            f"<table style='width:100%'>{''.join(rows)}</table>"
            f"<div style='margin-top:4px'><b>Alarms</b>{'<ul style=margin:0;padding-left:16px>' + alarm_rows + '</ul>' if alarm_rows else ' none'}</div>"
            "</div>"
        )
