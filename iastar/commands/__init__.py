"""One module per ``iastar`` subcommand; each exposes ``register(subparsers)``."""

COMMANDS = ("plan", "maps", "view", "bench")
"""Subcommand modules, in the order ``iastar --help`` lists them."""
