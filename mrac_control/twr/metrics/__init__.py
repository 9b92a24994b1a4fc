"""Metrics of tracking responses."""

__all__ = []
