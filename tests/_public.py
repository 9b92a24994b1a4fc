"""The public packages of mrac_control, for the tests that walk them."""

import importlib
import pkgutil

import mrac_control


def public_packages():
    """`mrac_control` and its subpackages whose names have no underscore."""
    names = ["mrac_control"] + [
        info.name for info in pkgutil.walk_packages(mrac_control.__path__,
                                                    "mrac_control.")
        if info.ispkg and not any(part.startswith("_")
                                  for part in info.name.split("."))]
    return [importlib.import_module(name) for name in names]
