"""Studies of the robot application."""

__all__ = []
