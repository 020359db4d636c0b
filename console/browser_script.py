"""Running a small script in a viser client: how the console speaks through the browser.

viser 1.1 has no public call for this; its plotly support sends ``RunJavascriptMessage`` to the client,
which evaluates the source once. :func:`run_script` sends that message to one client (not stored in
the scene, so a client that connects later does not replay it). If a viser release drops the
message, :func:`run_script` returns False and the console falls back to silence (and says so).
"""

from __future__ import annotations

import json
import logging

log = logging.getLogger("console.browser_script")


def run_script(client, source: str) -> bool:
    """Evaluate ``source`` in ``client``'s browser; False when this viser cannot."""
    try:
        from viser import _messages

        message = _messages.RunJavascriptMessage(source=source)
        client._websock_connection.queue_message(message)  # noqa: SLF001 - see the module docstring
        return True
    except Exception:  # noqa: BLE001
        log.warning("this viser cannot run scripts in the browser; browser speech is off", exc_info=True)
        return False


def speech_script(text: str) -> str:
    """JavaScript that speaks ``text`` with the browser's speech synthesis.

    ``window.__sdcSpoken`` lists what was handed to ``speechSynthesis.speak`` (appended only after
    ``speak`` returned); a browser without speech synthesis, a ``speak`` that throws or an utterance
    that fails (its ``error`` event; "interrupted"/"canceled" by the next number are not failures)
    is listed in ``window.__sdcSpeechErrors`` and logged to the browser console, never swallowed.
    """
    literal = json.dumps(str(text)[:200])
    return (
        "(function(){var t=" + literal + ",s=window.speechSynthesis;"
        "function fail(e){window.__sdcSpeechErrors=(window.__sdcSpeechErrors||[]).concat([t+': '+e]);"
        "console.warn('sdc speech: '+t+': '+e);}"
        "if(!s||typeof SpeechSynthesisUtterance==='undefined'){fail('this browser has no speech synthesis');return;}"
        "try{s.cancel();var u=new SpeechSynthesisUtterance(t);u.rate=1.0;"
        "u.onerror=function(ev){var e=ev&&ev.error||'error';if(e!=='interrupted'&&e!=='canceled'){fail(e);}};"
        "s.speak(u);window.__sdcSpoken=(window.__sdcSpoken||[]).concat([t]);"
        "}catch(e){fail(String(e));}})();"
    )
