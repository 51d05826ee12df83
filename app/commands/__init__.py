"""The command-line adapters: one module a subcommand group, each with ``register``.

They sit above every domain package (engine, simulator, hardware, speech, console, trials) and
are the only place that turns flags into calls; nothing below imports them.
"""
