"""mpac: Multi-Preference Actor Critic (Durugkar et al., 2018), reproduced end to end."""

__version__ = "0.1.0"
