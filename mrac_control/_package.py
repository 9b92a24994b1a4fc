"""The installed package's version, looked up in one place."""

import functools

__all__ = ["package_version"]


@functools.lru_cache(maxsize=1)
def package_version():
    """Return the installed version of mrac_control.

    Returns
    -------
    str
        The version of the installed distribution; ``'0+unknown'`` when
        the package runs from a source tree that is not installed.
    """
    from importlib import metadata

    try:
        return metadata.version("mrac_control")
    except metadata.PackageNotFoundError:
        return "0+unknown"
