"""A robot's model file made into a MuJoCo model that agrees with Bullet.

`load_spec` reads a URDF or an MJCF file into a `mujoco.MjSpec` with a
floating base, so that the same URDF has the same masses and frictions
on both engines; `joint_infos` reads the joints of a compiled model
into the engine-independent `JointInfo` records of
`mrac_control.twr.physics.find_drive`. Importing this module needs
`mujoco`.

The rules for a URDF, Bullet's where MuJoCo's differ:

- ``$(optenv NAME default)`` left unexpanded by xacro reads as its
  default; relative mesh paths are read from the URDF's folder (a
  ``package://pkg/`` prefix from the folders above it); visual shapes
  are dropped.
- A link without ``<inertial>`` has 1 kg at its frame origin (with the
  inertia of its collision shapes scaled to 1 kg, or that of a 2 mm
  cube without shapes), as Bullet gives it: the Husky weighs 50.003 kg
  on both, where MuJoCo alone gives such links no mass.
- A link's collision shapes have the sliding friction of its
  ``<contact><lateral_friction>``, else Bullet's default 0.5.
- The root link gets a free joint (MuJoCo welds a URDF's root to the
  world).

An MJCF keeps its own masses, frictions and contact settings; its
robot is the one body under the worldbody (its planes there are
dropped: the world brings the ground), given a free joint if it has
none.
"""

import os
import pathlib
import re
import xml.etree.ElementTree as ElementTree

import numpy as np

try:
    import mujoco
except ImportError as exc:
    raise ImportError(
        'the MuJoCo engine needs mujoco, the optional extra "mujoco": '
        'pip install "mrac_control[mujoco]" (from the index) or '
        'pip install ".[mujoco]" (from a clone)') from exc

from .detect import JointInfo

__all__ = ["load_spec", "joint_infos", "base_bodies", "BULLET_LINK_MASS",
           "BULLET_FRICTION"]

#: Mass (kg) Bullet gives a URDF link without ``<inertial>``.
BULLET_LINK_MASS = 1.0
#: Inertia (kg m^2) Bullet gives such a link without collision shapes.
BULLET_LINK_INERTIA = 6.6666666666666e-07
#: Sliding friction Bullet gives a URDF link without ``<contact>``.
BULLET_FRICTION = 0.5

_OPTENV = re.compile(r"\$\(optenv\s+[^\s)]+\s*([^)]*)\)")
_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge",
          int(mujoco.mjtJoint.mjJNT_SLIDE): "slide",
          int(mujoco.mjtJoint.mjJNT_BALL): "ball",
          int(mujoco.mjtJoint.mjJNT_FREE): "free"}
_ROUND = (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_SPHERE))


def _mesh_path(filename, folder):
    """An absolute mesh path for a URDF's mesh file name, if found."""
    name = filename
    if name.startswith("package://"):
        name = name[len("package://"):].split("/", 1)[-1]
        candidates = [p / name for p in [folder, *folder.parents]]
    else:
        candidates = [folder / name]
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate)
    return filename


def _read_urdf(path):
    """The URDF's tree, its xacro leftovers expanded and meshes found."""
    text = pathlib.Path(path).read_text()
    text = _OPTENV.sub(lambda match: match.group(1).strip(), text)
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        raise ValueError(f"model: {path!r} is not valid XML ({exc})") from None
    folder = pathlib.Path(path).resolve().parent
    for mesh in root.iter("mesh"):
        if mesh.get("filename"):
            mesh.set("filename", _mesh_path(mesh.get("filename"), folder))
    for old in root.findall("mujoco"):
        root.remove(old)
    extension = ElementTree.SubElement(root, "mujoco")
    ElementTree.SubElement(extension, "compiler", strippath="false",
                           discardvisual="true", fusestatic="false",
                           angle="radian")
    return root


def _urdf_limits(root):
    """{joint name: (velocity limit, effort limit)} of a URDF."""
    limits = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        value = lambda key: (float(limit.get(key)) if limit is not None
                             and limit.get(key) is not None else None)
        limits[joint.get("name")] = (value("velocity"), value("effort"))
    return limits


def _link_friction(link):
    contact = link.find("contact")
    friction = contact.find("lateral_friction") if contact is not None else None
    if friction is None or friction.get("value") is None:
        return BULLET_FRICTION
    return float(friction.get("value"))


def _bullet_masses(spec, root):
    """Bullet's rules for links without an inertial, and link frictions."""
    links = {link.get("name"): link for link in root.iter("link")}
    for name, link in links.items():
        body = spec.body(name)
        if body is None:
            continue
        for geom in body.geoms:
            geom.friction = [_link_friction(link), 0.0, 0.0]
        if link.find("inertial") is None:
            body.mass = BULLET_LINK_MASS
            body.ipos = [0.0, 0.0, 0.0]
            body.inertia = [BULLET_LINK_INERTIA] * 3
            body.explicitinertial = True
            body.fullinertia = [np.nan] * 6
    return [n for n, link in links.items() if link.find("inertial") is None
            and spec.body(n) is not None and spec.body(n).geoms]


def _shape_inertia(spec, names):
    """Links without an inertial but with shapes: their shapes' inertia."""
    if not names:
        return
    for name in names:
        spec.body(name).explicitinertial = False
    model = spec.compile()
    for name in names:
        body = model.body(name)
        scale = BULLET_LINK_MASS / max(float(body.mass[0]), 1e-12)
        spec_body = spec.body(name)
        spec_body.explicitinertial = True
        spec_body.mass = BULLET_LINK_MASS
        spec_body.inertia = np.maximum(body.inertia * scale,
                                       BULLET_LINK_INERTIA)
        spec_body.iquat = body.iquat
        spec_body.ipos = [0.0, 0.0, 0.0]


def _robot_body(spec, path):
    """The robot's root: the one body under the worldbody."""
    bodies = list(spec.worldbody.bodies)
    if len(bodies) != 1:
        raise ValueError(f"model: expected one robot body under the "
                         f"worldbody of {path!r}, found "
                         f"{[b.name for b in bodies]}")
    return bodies[0]


def _float_root(body):
    joints = list(body.joints)
    if not joints:
        body.add_freejoint()
    elif not (len(joints) == 1
              and joints[0].type == mujoco.mjtJoint.mjJNT_FREE):
        raise ValueError(f"model: the root body {body.name!r} has joints "
                         f"{[j.name for j in joints]}; expected none or "
                         f"one free joint (a robot on the ground)")


def load_spec(path):
    """Read a URDF or MJCF file into a spec with a floating base.

    Parameters
    ----------
    path : str
        Absolute path of a ``.urdf`` or ``.xml`` file.

    Returns
    -------
    spec : mujoco.MjSpec
        With the rules of this module applied, not compiled.
    limits : dict
        For a URDF, ``{joint: (velocity limit, effort limit)}`` (None
        where absent); empty for an MJCF.

    Raises
    ------
    ValueError
        If the file cannot be read or compiled, or its robot is not one
        body (with no joint or a free one) under the worldbody.
    """
    try:
        if path.lower().endswith(".urdf"):
            tree = _read_urdf(path)
            spec = mujoco.MjSpec.from_string(
                ElementTree.tostring(tree, encoding="unicode"))
            spec.modelfiledir = os.path.dirname(path)
            shaped = _bullet_masses(spec, tree)
            limits = _urdf_limits(tree)
        else:
            spec = mujoco.MjSpec.from_file(path)
            for geom in list(spec.worldbody.geoms):
                if geom.type == mujoco.mjtGeom.mjGEOM_PLANE:
                    spec.delete(geom)
            shaped, limits = [], {}
        _float_root(_robot_body(spec, path))
        _shape_inertia(spec, shaped)
    except (ValueError, TypeError) as exc:
        if str(exc).startswith("model:"):
            raise
        raise ValueError(f"model: MuJoCo cannot read {path!r} ({exc})") \
            from None
    return spec, limits


def base_bodies(model, root):
    """Ids of the bodies welded to the root body (the base), root first."""
    return [b for b in range(model.nbody) if model.body_weldid[b] == root
            and b != 0]


def _radius(model, body):
    """Radius of the body's first collision cylinder or sphere, or None."""
    for g in range(model.body_geomadr[body],
                   model.body_geomadr[body] + model.body_geomnum[body]):
        collides = model.geom_contype[g] or model.geom_conaffinity[g]
        if collides and int(model.geom_type[g]) in _ROUND:
            return float(model.geom_size[g, 0])
    return None


def _actuator_limits(model, joint):
    """(velocity, effort) limits from the model's actuators on a joint."""
    velocity = effort = None
    for a in range(model.nu):
        if (model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT
                or model.actuator_trnid[a, 0] != joint):
            continue
        if model.actuator_forcelimited[a]:
            effort = float(np.max(np.abs(model.actuator_forcerange[a])))
        servo = (model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
                 and model.actuator_biasprm[a, 1] == 0
                 and model.actuator_biasprm[a, 2] < 0)
        if servo and model.actuator_ctrllimited[a]:
            velocity = float(np.max(np.abs(model.actuator_ctrlrange[a])))
    if model.jnt_actfrclimited[joint]:     # it clamps the servo's force
        clamp = float(np.max(np.abs(model.jnt_actfrcrange[joint])))
        effort = clamp if effort is None else min(effort, clamp)
    return velocity, effort


def joint_infos(model, data, root, limits):
    """The joints of a compiled model, in the base frame at rest.

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The data's kinematics computed with the root at the origin.
    root : int
        Body id of the robot's root.
    limits : dict
        URDF joint limits (see `load_spec`); an MJCF's come from its
        actuators (a velocity servo's control range, a force range) and
        its joints' actuator force ranges.

    Returns
    -------
    list of JointInfo
        Every joint but the root's free joint.
    """
    rotation = data.xmat[root].reshape(3, 3)
    joints = []
    for j in range(model.njnt):
        body = model.jnt_bodyid[j]
        if body == root:
            continue
        name = model.joint(j).name
        if name in limits:
            velocity, effort = limits[name]
        else:
            velocity, effort = _actuator_limits(model, j)
        parent = model.body_parentid[body]
        joints.append(JointInfo(
            name=name, kind=_KINDS[int(model.jnt_type[j])],
            parent_is_base=bool(model.body_weldid[parent] == root),
            axis=rotation.T @ data.xaxis[j],
            position=rotation.T @ (data.xanchor[j] - data.xpos[root]),
            radius=_radius(model, body), velocity_limit=velocity,
            effort_limit=effort))
    return joints
