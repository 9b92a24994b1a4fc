"""Many runs of the robot at once."""

__all__ = []
