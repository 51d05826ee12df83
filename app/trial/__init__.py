"""Scripted usability trials (``trial-log.md``): scripts, crash-safe logs, summaries, replay.

- :mod:`app.trial.script` reads and checks a trial script (``trials/*.yaml``) before anything
  runs, so a bad script is one clear line (exit status 2), never a half-run trial.
- :mod:`app.trial.runner` runs a script against the real console, headless: the same
  :class:`~app.console.session.ConsoleSession` a live user drives, keys in, speech out, every
  event logged as one fsync'd JSON line.
- :mod:`app.trial.logs` reads logs back, skipping a torn last line with a note.
- :mod:`app.trial.summary` turns logs into per-session and per-task figures (text and CSV).
- :mod:`app.trial.replay` replays a log's keys and walks and reports what was said differently.
"""
