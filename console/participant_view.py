"""The participant's page: just the countdown and the clock, large (a second viser server, port + 1).

No controls and no study information: what the participant sees is what the paper's participant
heard (the countdown) plus the running clock, with the task's human name ("Trial 2: Toy on peg").
The readout covers the whole page, viser's panel (its title and settings icon) included. The hint
"click once ... to speak" shows only when the countdown is spoken by this browser (``speech_hint``).
After the three tasks the experimenter puts the questionnaire here (its own elements, built by
:class:`console.panels.questionnaire.ParticipantQuestionnaire`; the readout steps aside meanwhile).
"""

from __future__ import annotations

import viser

from console.display_text import Display

ELEMENT_ID = "sdc-participant-display"
HINT = "Click once on this page so that it can speak the countdown."


class ParticipantView:
    """A viser server showing one :class:`Display` in large type."""

    def __init__(self, host: str, port: int, *, speech_hint: bool = False) -> None:
        self.server = viser.ViserServer(host=host, port=port, label="Participant", verbose=False)
        self.server.gui.configure_theme(control_width="large", show_logo=False, show_share_button=False, dark_mode=False)
        self.server.scene.set_global_visibility(False)
        self.speech_hint = speech_hint
        self._html = self.server.gui.add_html(self._render(Display("idle", "Please wait")))
        self._shown: Display | None = None

    def set_speech_hint(self, on: bool) -> None:
        """Show the "click once to let this page speak" hint (browser speech only)."""
        if on != self.speech_hint:
            self.speech_hint = on
            self._html.content = self._render(self._shown or Display("idle", "Please wait"))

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

    def _render(self, display: Display) -> str:
        hint = HINT if self.speech_hint else ""
        if display.phase == "idle":  # the participant needs no "no trial running" or robot set-up detail
            return Display("idle", "Please wait", "", display.trial_id).html(size="12vh", element_id=ELEMENT_ID,
                                                                              fullscreen=True, footnote=hint)
        return display.html(size="30vh", element_id=ELEMENT_ID, fullscreen=True, footnote=hint)

    def questionnaire_shown(self, shown: bool) -> None:
        """The questionnaire (console/panels/questionnaire.py) is on this page: the clock steps aside."""
        self._html.visible = not shown

    def close(self) -> None:
        self.server.stop()
