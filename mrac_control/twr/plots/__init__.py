"""Figures of tracking responses."""

__all__ = []
