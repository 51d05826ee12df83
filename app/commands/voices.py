"""``guidedog voices``: list the voice profiles and say a sample with each."""

from __future__ import annotations

import argparse
import sys

from app.config import Config
from app.phrasing import Phraser
from app.speech.speaker import make_speaker
from app.speech.voices import all_voices, find_voice


def register(subparsers: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add the ``voices`` subcommand."""
    p = subparsers.add_parser(
        "voices", parents=[common], help="list the voice profiles and say a sample with each",
        description="List the voice profiles (the bundled ones, then yours in "
                    "$XDG_DATA_HOME/guidedog/voices, or those of speech.voices_dir) and say a "
                    "sample sentence with each; with --voice NAME, only that one.")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    """List the profiles on stdout, one line each, and say each one's sample.

    Raises:
        ConfigError: a profile is invalid, or ``--voice`` names none.
    """
    speech = config.speech
    if getattr(args, "voice", None):
        profiles = [find_voice(speech, args.voice)]
    else:
        profiles = list(all_voices(speech).values())
    phraser = Phraser.from_config(speech)
    with make_speaker(config, stream=sys.stdout) as speaker:
        for profile in profiles:
            voice = profile.for_language(speech.language)
            print(phraser.message("voice_line", name=voice.name, voice=voice.voice,
                                  rate=voice.rate, pitch=voice.pitch, volume=voice.volume,
                                  word_gap=voice.word_gap, language=voice.language),
                  flush=True)
            speaker.set_voice(voice)
            speaker.say(phraser.message("voice_sample", name=voice.name), "browse")
            speaker.wait_idle(30.0)
    return 0
