"""Errors shared across the package (kept apart so any module can import them)."""


class ConfigError(ValueError):
    """A bad configuration or input file, with a message of one line."""
