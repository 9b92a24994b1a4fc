"""Sweeps and Monte Carlo draws."""

__all__ = []
