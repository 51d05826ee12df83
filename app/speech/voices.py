"""Voice profiles: ``voices/*.yaml``, one profile a file, named after the file."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from app.config import ROOT, SpeechConfig
from app.errors import ConfigError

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
    """The folder of voice profiles: ``speech.voices_dir``, or ``voices/`` in the project.

    A relative folder is taken relative to the project root.
    """
    if not speech.voices_dir:
        return ROOT / "voices"
    path = Path(speech.voices_dir)
    return path if path.is_absolute() else ROOT / path


def load_voice(path: Path) -> VoiceProfile:
    """Read and check one profile.

    Args:
        path: a ``*.yaml`` voice file.

    Returns:
        The profile.

    Raises:
        ConfigError: one line naming the file, the key, the value and what was expected.
    """
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the voice profile ({exc.strerror})") from None
    except yaml.YAMLError:
        raise ConfigError(f"{path}: not valid YAML; expected a mapping of voice keys") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of voice keys, found {data!r}")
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


def find_voice(speech: SpeechConfig, name: str | None = None) -> VoiceProfile:
    """The profile ``name`` (default ``speech.voice``) from the configured folder.

    Raises:
        ConfigError: no such profile, or it is invalid.
    """
    name = name or speech.voice
    folder = voices_dir(speech)
    path = folder / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in folder.glob("*.yaml"))) or "none"
        raise ConfigError(f"speech.voice = {name!r}: no such voice profile in {folder}; "
                          f"expected one of {known}")
    return load_voice(path)
