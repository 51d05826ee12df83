"""Voice profiles: ``voices/*.yaml``, one profile a file, named after the file.

The profiles are the bundled ones (``voices/`` in the package), then the user's own in
``$XDG_DATA_HOME/guidedog/voices`` (a bundled name wins), or only those of ``speech.voices_dir``
when it is set. A profile is chosen by NAME, never by path.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app import resources
from app.config import SpeechConfig
from app.errors import ConfigError
from app.yamlfile import read_yaml, short

# key -> (type, min, max); voice and language are strings.
_NUMBERS: dict[str, tuple[int, int]] = {
    "rate": (80, 450), "pitch": (0, 99), "volume": (0, 200), "word_gap": (0, 100)}
_LANGUAGES = ("en", "es", "nb")


@dataclass(frozen=True)
class VoiceProfile:
    """How one voice sounds.

    Attributes:
        name: the profile's name (its file name without ``.yaml``).
        voice: the espeak-ng voice, e.g. ``en``, ``en-gb``, ``es``, ``nb``.
        rate: words per minute (80..450).
        pitch: 0..99.
        volume: espeak-ng amplitude 0..200.
        word_gap: pause between words, units of 10 ms.
        language: the message language the voice is for: en, es or nb.
    """

    name: str
    voice: str = "en"
    rate: int = 175
    pitch: int = 50
    volume: int = 100
    word_gap: int = 0
    language: str = "en"

    def for_language(self, language: str) -> VoiceProfile:
        """This profile speaking ``language``: the espeak-ng voice of that language if the
        profile is for another one, the same rate, pitch, volume and gap."""
        if language == self.language:
            return self
        return dataclasses.replace(self, voice=language, language=language)

    def espeak_args(self) -> list[str]:
        """The espeak-ng options for this voice (``-v -s -p -a -g``)."""
        return ["-v", self.voice, "-s", str(self.rate), "-p", str(self.pitch),
                "-a", str(self.volume), "-g", str(self.word_gap)]


def voices_dir(speech: SpeechConfig) -> Path:
    """The first folder of voice profiles: ``speech.voices_dir`` (a relative one from the
    working folder), else the bundled ``voices/``."""
    return voice_folders(speech)[0]


def voice_folders(speech: SpeechConfig) -> list[Path]:
    """Where profiles are looked up, in order: ``speech.voices_dir`` alone when it is set,
    else the bundled folder, then the user's own."""
    if speech.voices_dir:
        return [Path(speech.voices_dir).expanduser()]
    return list(resources.folders("voices"))


def load_voice(path: Path) -> VoiceProfile:
    """Read and check one profile.

    Args:
        path: a ``*.yaml`` voice file.

    Returns:
        The profile.

    Raises:
        ConfigError: one line naming the file, the key, the value and what was expected.
    """
    data = read_yaml(path, ConfigError, what="voice profile",
                     expected="a mapping of voice keys")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of voice keys, found {short(data)}")
    fields = [f.name for f in dataclasses.fields(VoiceProfile) if f.name != "name"]
    values: dict[str, Any] = {}
    for key, value in data.items():
        if key not in fields:
            raise ConfigError(f"{path}: {key} = {value!r}: unknown key; expected one of "
                              + ", ".join(fields))
        if key in _NUMBERS:
            lo, hi = _NUMBERS[key]
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(f"{path}: {key} = {value!r}: expected a whole number "
                                  f"{lo}..{hi}")
            if not lo <= value <= hi:
                raise ConfigError(f"{path}: {key} = {value!r}: out of range; expected "
                                  f"{lo}..{hi}")
        elif key == "language":
            if value not in _LANGUAGES:
                raise ConfigError(f"{path}: {key} = {value!r}: expected one of "
                                  + ", ".join(_LANGUAGES))
        elif not isinstance(value, str) or not value.strip() or value.startswith("-"):
            raise ConfigError(f"{path}: {key} = {value!r}: expected an espeak-ng voice name")
        values[key] = value
    missing = [f for f in fields if f not in values]
    if missing:
        raise ConfigError(f"{path}: {missing[0]}: missing; expected every key of "
                          + ", ".join(fields))
    return VoiceProfile(name=path.stem, **values)


def load_voices(folder: Path) -> dict[str, VoiceProfile]:
    """Every profile in a folder, by name, sorted.

    Raises:
        ConfigError: the folder has no profiles, or one of them is invalid.
    """
    files = sorted(folder.glob("*.yaml"))
    if not files:
        raise ConfigError(f"{folder}: no voice profiles (*.yaml) found")
    return {f.stem: load_voice(f) for f in files}


def all_voices(speech: SpeechConfig) -> dict[str, VoiceProfile]:
    """Every profile of :func:`voice_folders`, by name, sorted (a bundled name wins).

    Raises:
        ConfigError: there are none, or one of them is invalid.
    """
    files: dict[str, Path] = {}
    for folder in voice_folders(speech):
        for path in sorted(folder.glob("*.yaml")) if folder.is_dir() else ():
            files.setdefault(path.stem, path)
    if not files:
        raise ConfigError(f"{voices_dir(speech)}: no voice profiles (*.yaml) found")
    return {name: load_voice(files[name]) for name in sorted(files)}


def find_voice(speech: SpeechConfig, name: str | None = None) -> VoiceProfile:
    """The profile ``name`` (default ``speech.voice``) from :func:`voice_folders`, at the
    user's speech rate ``speech.rate_wpm`` when that is set.

    Raises:
        ConfigError: not a NAME, no such profile, or it is invalid.
    """
    name = name or speech.voice
    folders = voice_folders(speech)
    found = [folder / f"{name}.yaml" for folder in folders]
    path = next((p for p in found if p.is_file()), None) \
        if resources.is_name(name) else None
    if path is None:
        known = sorted({p.stem for folder in folders for p in folder.glob("*.yaml")})
        raise ConfigError(f"speech.voice = {short(name)}: no such voice profile in "
                          + " or ".join(str(f) for f in folders)
                          + "; expected one of " + (", ".join(known) or "none"))
    profile = load_voice(path)
    if speech.rate_wpm:
        lo, hi = _NUMBERS["rate"]
        if not lo <= speech.rate_wpm <= hi:
            raise ConfigError(f"speech.rate_wpm = {speech.rate_wpm}: out of range; expected 0 "
                              f"(the profile's rate) or {lo}..{hi}")
        profile = dataclasses.replace(profile, rate=speech.rate_wpm)
    return profile
