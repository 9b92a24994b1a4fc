"""The controllers of the TWR application."""

__all__ = []
