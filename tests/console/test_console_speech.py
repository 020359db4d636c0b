"""The countdown is spoken for real: espeak-ng writes it as audio, the browser's speechSynthesis.speak is called."""

from __future__ import annotations

import os
import shutil
import wave

import numpy as np
import pytest

from console import Speaker
from console.browser_script import speech_script

from console_helpers import launch_chromium, skip_without_chromium

COUNTDOWN = ["5", "4", "3", "2", "1", "Go"]


def _samples(path) -> tuple[np.ndarray, int]:
    with wave.open(str(path)) as w:
        assert w.getsampwidth() == 2 and w.getnchannels() == 1
        return np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").astype(np.float64), w.getframerate()


@pytest.mark.skipif(shutil.which("espeak-ng") is None and not os.environ.get("CI"),
                    reason="espeak-ng is missing (scripts/apt-packages lists it)")
def test_espeak_speaks_each_countdown_number_as_audible_audio(tmp_path):
    # The Speaker's own espeak-ng command line, run through a wrapper that adds `-w FILE` so the audio
    # lands in a WAV instead of a sound card this machine may not have.
    wrapper = tmp_path / "espeak-ng"
    wrapper.write_text('#!/bin/sh\nfor last; do :; done\nexec "%s" -w "%s/$last.wav" "$@"\n'
                       % (shutil.which("espeak-ng"), tmp_path))
    wrapper.chmod(0o755)
    speaker = Speaker("espeak", espeak=str(wrapper))
    assert speaker.mode == "espeak"
    for phrase in COUNTDOWN:
        speaker.say(phrase)
        assert speaker.wait(30.0), f"espeak-ng still speaking {phrase!r} after 30 s"
    speaker.close()
    assert speaker.spoken == COUNTDOWN
    audio = {}
    for phrase in COUNTDOWN:
        samples, rate = _samples(tmp_path / f"{phrase}.wav")
        duration_s, rms = len(samples) / rate, float(np.sqrt(np.mean(samples**2)))
        assert 0.15 < duration_s < 3.0, (phrase, duration_s)  # a word, not a click or a stuck stream
        assert rms > 500.0, (phrase, rms)  # of 32767: audible speech, not silence
        audio[phrase] = samples
    assert not np.array_equal(audio["5"][:2000], audio["Go"][:2000])  # each number is its own word


@pytest.mark.browser
@skip_without_chromium
def test_the_browser_script_hands_the_phrase_to_speech_synthesis_and_reports_failures():
    from playwright.sync_api import sync_playwright

    spy = """(() => { window.__spy = [];
        const speak = window.speechSynthesis.speak.bind(window.speechSynthesis);
        window.speechSynthesis.speak = (u) => { window.__spy.push([u.text, u.rate]); return speak(u); }; })()"""
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        try:
            page = browser.new_page()
            page.add_init_script(spy)
            page.goto("data:text/html,<p>participant view</p>")  # a navigation runs the init script
            page.evaluate(speech_script('3 "quoted" </script>'))
            assert page.evaluate("window.__spy") == [['3 "quoted" </script>', 1.0]]
            assert page.evaluate("window.__sdcSpoken") == ['3 "quoted" </script>']
            # speak() throws: not recorded as spoken, the error is reported
            page.evaluate("() => { window.speechSynthesis.speak = () => { throw new Error('no voice'); }; }")
            page.evaluate(speech_script("2"))
            assert page.evaluate("window.__sdcSpoken") == ['3 "quoted" </script>']
            assert page.evaluate("window.__sdcSpeechErrors").count("2: Error: no voice") == 1
            # no speech synthesis at all
            page.evaluate("() => { Object.defineProperty(window, 'speechSynthesis', {value: undefined}); }")
            page.evaluate(speech_script("1"))
            assert "1: this browser has no speech synthesis" in page.evaluate("window.__sdcSpeechErrors")
        finally:
            browser.close()
