"""Voice profiles: the bundled ones load; bad ones raise one clear ConfigError line."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.config import ROOT, load_config
from app.errors import ConfigError
from app.speech.voices import all_voices, find_voice, load_voice, load_voices, voices_dir

GOOD = "voice: en\nrate: 175\npitch: 50\nvolume: 100\nword_gap: 0\nlanguage: en\n"


def test_bundled_profiles_include_default_fast_and_slow():
    voices = load_voices(ROOT / "voices")
    assert {"default", "fast", "slow"} <= set(voices)
    assert voices["fast"].rate > voices["default"].rate > voices["slow"].rate
    assert voices["default"].espeak_args() == ["-v", "en", "-s", "175", "-p", "50", "-a",
                                               "100", "-g", "0"]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(("text", "expected"), [
    (GOOD + "colour: red\n", "colour = 'red': unknown key; expected one of"),
    (GOOD.replace("rate: 175", "rate: fast"), "rate = 'fast': expected a whole number"),
    (GOOD.replace("rate: 175", "rate: 1000"), "rate = 1000: out of range; expected 80..450"),
    (GOOD.replace("pitch: 50", "pitch: true"), "pitch = True: expected a whole number"),
    (GOOD.replace("language: en", "language: de"), "language = 'de': expected one of"),
    (GOOD.replace("voice: en", "voice: 5"), "voice = 5: expected an espeak-ng voice name"),
    (GOOD.replace("volume: 100\n", ""), "volume: missing"),
    ("- a list\n", "expected a mapping"),
    ("rate: [\n", "not valid YAML"),
])
def test_bad_profiles_name_file_key_value_and_expectation(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_voice(path)
    message = str(err.value)
    assert str(path) in message and expected in message
    assert "\n" not in message


def test_a_good_profile_is_named_after_its_file(tmp_path):
    assert load_voice(write(tmp_path, GOOD)).name == "mine"


def test_find_voice_uses_the_configured_folder(tmp_path):
    write(tmp_path, GOOD)
    speech = load_config(overrides={"speech": {"voices_dir": str(tmp_path), "voice": "mine"}})
    assert voices_dir(speech.speech) == tmp_path
    assert find_voice(speech.speech).name == "mine"
    with pytest.raises(ConfigError, match=r"'nope': no such voice profile.*expected one of mine"):
        find_voice(speech.speech, "nope")


def test_an_empty_folder_is_an_error(tmp_path):
    with pytest.raises(ConfigError, match="no voice profiles"):
        load_voices(tmp_path)


def test_the_users_own_voices_are_found_by_name_after_the_bundled_ones(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    mine = tmp_path / "guidedog" / "voices"
    mine.mkdir(parents=True)
    (mine / "calm.yaml").write_text(GOOD.replace("rate: 175", "rate: 140"))
    (mine / "fast.yaml").write_text(GOOD)                  # a bundled name wins
    speech = load_config().speech
    assert find_voice(speech, "calm").rate == 140
    assert find_voice(speech, "fast") == load_voice(ROOT / "voices" / "fast.yaml")
    assert list(all_voices(speech)) == ["calm", "default", "fast", "slow"]
    with pytest.raises(ConfigError, match=r"expected one of calm, default, fast, slow"):
        find_voice(speech, "loud")


def test_the_saved_speech_rate_is_the_rate_of_the_configured_voice():
    speech = load_config(overrides={"speech": {"rate_wpm": 210, "voice": "slow"}}).speech
    assert find_voice(speech).rate == 210 and find_voice(speech).pitch == 45
    assert find_voice(load_config().speech).rate == 175          # 0: the profile's own
    with pytest.raises(ConfigError, match=r"speech.rate_wpm = 50: out of range"):
        find_voice(load_config(overrides={"speech": {"rate_wpm": 50}}).speech)
