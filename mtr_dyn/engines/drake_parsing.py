"""What Drake is given and what it says: the prepared model text, its log, its joints.

Drake's parser reads geometry (``<visual>``/``<collision>``) and would need the meshes
behind ``package://`` URLs; dynamics needs none of it, so the URDF text is stripped of
geometry before parsing (no package map, no file access beyond the URDF itself).
Besides geometry, two URDF elements are removed, both without effect on what is
compared:

* ``<transmission>``: Drake turns them into joint actuators and refuses a file whose
  transmission names a joint that does not exist (talos_left_arm, measured with
  drake 1.51.1); our armature comes from the SRDF, added as actuators of our own.
* ``<mimic>``: our layout makes mimic joints independent dofs (as Pinocchio with
  ``mimic=False``); Drake would add a coupler constraint, which leaves M, the bias
  and the Jacobians unchanged, but it refuses a mimic on a fixed joint
  (talos: ``gripper_left_inner_double_joint``, measured).

Drake logs through Python's ``logging`` (logger ``"drake"``): :func:`captured_drake_log`
collects those lines for the adapter's ``engine_messages`` instead of printing them.
"""

from __future__ import annotations

import contextlib
import logging
import xml.etree.ElementTree as StdET
from collections.abc import Iterator
from pathlib import Path

#: Python logger pydrake forwards Drake's (spdlog) messages to.
DRAKE_LOGGER = "drake"
#: URDF elements removed before Drake parses the text (see the module docstring).
STRIPPED_URDF_TAGS = ("visual", "collision", "transmission", "mimic")
#: Drake joint classes that are one-dof joints of our layout.
ONE_DOF_JOINTS = ("RevoluteJoint", "PrismaticJoint")


class _ListHandler(logging.Handler):
    def __init__(self, sink: list[str]) -> None:
        super().__init__(logging.DEBUG)
        self.sink = sink

    def emit(self, record: logging.LogRecord) -> None:
        self.sink.append(f"{record.levelname.lower()}: {record.getMessage()}")


@contextlib.contextmanager
def captured_drake_log() -> Iterator[list[str]]:
    """Collect Drake's log lines (``"warning: <file>:47: The tag ... is ignored"``) for
    the duration of the block; nothing reaches the terminal or the root logger."""
    logger = logging.getLogger(DRAKE_LOGGER)
    lines: list[str] = []
    handler = _ListHandler(lines)
    saved = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield lines
    finally:
        logger.removeHandler(handler)
        logger.propagate = saved


def _parse(path: str) -> StdET.Element:
    from defusedxml import ElementTree as SafeET

    return SafeET.parse(path, forbid_dtd=False, forbid_entities=True).getroot()


def stripped_text(root: StdET.Element, tags: tuple[str, ...]) -> tuple[str, dict[str, int]]:
    """The XML text without the elements named in ``tags`` (anywhere), and how many of
    each were removed."""
    removed = dict.fromkeys(tags, 0)
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in removed:
                parent.remove(child)
                removed[child.tag] += 1
    return StdET.tostring(root, encoding="unicode"), removed


def drake_urdf_text(urdf_path: str | Path) -> tuple[str, str, tuple[str, ...]]:
    """``(text, root link, notes)``: the URDF Drake is given (see the module docstring),
    the link that is no joint's child, and one note per kind of element removed."""
    root = _parse(str(urdf_path))
    links = [link.get("name", "") for link in root.iter("link")]
    children = {
        c.get("link") for j in root.iter("joint") if (c := j.find("child")) is not None
    }
    roots = [n for n in links if n not in children]
    text, removed = stripped_text(root, STRIPPED_URDF_TAGS)
    notes = tuple(
        f"removed {n} <{tag}> element(s) before parsing" for tag, n in removed.items() if n
    )
    return text, (roots[0] if roots else ""), notes


def urdf_link_names(urdf_path: str | Path) -> list[str]:
    """The ``<link>`` names of a URDF, in file order."""
    return [link.get("name", "") for link in _parse(str(urdf_path)).iter("link")]


def joint_kind(joint) -> str:
    """Drake's joint class name (``RevoluteJoint``, ``WeldJoint``, ``BallRpyJoint``...)."""
    return type(joint).__name__


def refusal_text(exc: BaseException) -> str:
    """Drake's exception text on one line, ``<literal-string>`` named as the model text."""
    return " ".join(str(exc).replace("<literal-string>", "<model text>").split())
