"""The robots of the TWR application."""

__all__ = []
