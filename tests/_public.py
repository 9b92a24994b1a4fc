"""The public packages of mrac_control, for the tests that walk them."""

import importlib
import pkgutil

import mrac_control

#: Public modules that are not packages but have their own API page (the
#: Bullet ones: they need the ``bullet`` extra, so no package imports them).
PUBLIC_MODULES = ("mrac_control.twr.bullet",
                  "mrac_control.twr.studies.husky",
                  "mrac_control.twr.studies.husky_study",
                  "mrac_control.twr.studies.physics_study")


def public_packages():
    """`mrac_control` and its subpackages whose names have no underscore."""
    names = ["mrac_control"] + [
        info.name for info in pkgutil.walk_packages(mrac_control.__path__,
                                                    "mrac_control.")
        if info.ispkg and not any(part.startswith("_")
                                  for part in info.name.split("."))]
    return [importlib.import_module(name) for name in names]
