"""The participant's page: just the countdown and the clock, large (a second viser server, port + 1).

No controls and no study information: what the participant sees is what the paper's participant
heard (the countdown) plus the running clock. One click on the page lets the browser speak. After the
three tasks the experimenter puts the questionnaire here (its own elements, built by
:class:`console.panels.questionnaire.ParticipantQuestionnaire`).
"""

from __future__ import annotations

import viser

from console.display_text import Display

ELEMENT_ID = "sdc-participant-display"


class ParticipantView:
    """A viser server showing one :class:`Display` in large type."""

    def __init__(self, host: str, port: int) -> None:
        self.server = viser.ViserServer(host=host, port=port, label="Participant", verbose=False)
        self.server.gui.configure_theme(control_width="large", show_logo=False, show_share_button=False, dark_mode=False)
        self.server.scene.set_global_visibility(False)
        self._html = self.server.gui.add_html(self._render(Display("idle", "Please wait")))
        self.server.gui.add_markdown("<small>Click once on this page so that it can speak the countdown.</small>")
        self._shown: Display | None = None

    @property
    def port(self) -> int:
        return self.server.get_port()

    def clients(self):
        return list(self.server.get_clients().values())

    def show(self, display: Display) -> None:
        """Show ``display`` (sent only when it changed)."""
        if display == self._shown:
            return
        self._shown = display
        self._html.content = self._render(display)

    @staticmethod
    def _render(display: Display) -> str:
        if display.phase == "idle":  # the participant needs no "no trial running" or robot set-up detail
            return Display("idle", "Please wait", "", display.trial_id).html(size="12vh", element_id=ELEMENT_ID, fullscreen=True)
        return display.html(size="30vh", element_id=ELEMENT_ID, fullscreen=True)

    def questionnaire_shown(self, shown: bool) -> None:
        """The questionnaire (console/panels/questionnaire.py) is on this page: the clock steps aside."""
        self._html.visible = not shown

    def close(self) -> None:
        self.server.stop()
