"""Speech: a priority queue in front of espeak-ng, speech-dispatcher, text or a recorder."""

from app.speech.backends import (
    Backend,
    EspeakBackend,
    NoneBackend,
    Playback,
    RecordBackend,
    TextBackend,
    Utterance,
    UtteranceRecord,
    WavBackend,
)
from app.speech.queue import PRIORITIES, Message, Priority, SpeechQueue
from app.speech.speaker import Speaker, SpeechEvent, make_backend, make_speaker
from app.speech.voices import VoiceProfile, find_voice, load_voice, load_voices, voices_dir

__all__ = [
    "PRIORITIES",
    "Backend",
    "EspeakBackend",
    "Message",
    "NoneBackend",
    "Playback",
    "Priority",
    "RecordBackend",
    "Speaker",
    "SpeechEvent",
    "SpeechQueue",
    "TextBackend",
    "Utterance",
    "UtteranceRecord",
    "VoiceProfile",
    "WavBackend",
    "find_voice",
    "load_voice",
    "load_voices",
    "make_backend",
    "make_speaker",
    "voices_dir",
]
