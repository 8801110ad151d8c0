#!/usr/bin/env python3
"""Regenerates the malformed-input corpus of this folder (see README.md).

Each URDF here is the built-in humanoid (crates/sqd-sim/robots/sqd_humanoid.urdf)
with exactly one defect, so the loaders are tested on a realistic 12-joint
robot and the error must name the one damaged element. The MCAP files are
small hand-built logs (written with the `mcap` package) and byte garbage.

The expected error of every file is in manifest.json, which is written by hand,
not by this script. Run from anywhere: `python3 tests/data/malformed/generate.py`.
"""

from __future__ import annotations

import io
import math
import random
import re
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
BUILTIN = HERE.parents[2] / "crates" / "sqd-sim" / "robots" / "sqd_humanoid.urdf"


def replace_once(text: str, old: str, new: str) -> str:
    """`text` with the single occurrence of `old` replaced (fails loudly otherwise)."""
    count = text.count(old)
    if count != 1:
        raise SystemExit(f"expected exactly one {old!r} in the built-in URDF, found {count}")
    return text.replace(old, new)


def link_block(text: str, link: str) -> str:
    """The `<link name="LINK">...</link>` element of `link`."""
    m = re.search(rf'<link name="{link}">.*?</link>', text, re.S)
    if m is None:
        raise SystemExit(f"no link {link}")
    return m.group(0)


def joint_block(text: str, joint: str) -> str:
    """The `<joint name="JOINT" ...>...</joint>` element of `joint`."""
    m = re.search(rf'<joint name="{joint}" .*?</joint>', text, re.S)
    if m is None:
        raise SystemExit(f"no joint {joint}")
    return m.group(0)


def in_link(text: str, link: str, old: str, new: str) -> str:
    """Replaces `old` by `new` inside the element of `link` only."""
    block = link_block(text, link)
    return replace_once(text, block, replace_once(block, old, new))


def in_joint(text: str, joint: str, old: str, new: str) -> str:
    """Replaces `old` by `new` inside the element of `joint` only."""
    block = joint_block(text, joint)
    return replace_once(text, block, replace_once(block, old, new))


def urdfs(base: str) -> dict[str, str]:
    """File name → text of every malformed URDF."""
    thigh_inertial = re.search(r"<inertial>.*?</inertial>", link_block(base, "L_THIGH"), re.S).group(0)
    head = link_block(base, "HEAD")
    sphere = '<sphere radius="0.12"/>'
    return {
        # Inertia.
        "missing_inertia.urdf": in_link(base, "L_THIGH", thigh_inertial, ""),
        "inertial_without_mass.urdf": in_link(base, "L_SHANK", '<mass value="', '<massless value="'),
        "negative_mass.urdf": in_link(base, "R_SHANK", '<mass value="', '<mass value="-'),
        "inertia_not_positive_definite.urdf": in_link(base, "L_FOOT", 'ixx="', 'ixx="-'),
        # Principal moments 1, 0.1, 0.1: positive definite, but 0.1 + 0.1 < 1.
        "inertia_triangle_inequality.urdf": in_link(
            base,
            "R_THIGH",
            re.search(r"<inertia [^>]*/>", link_block(base, "R_THIGH")).group(0),
            '<inertia ixx="1.0" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>',
        ),
        # A point mass (all-zero inertia) is a valid link, but L_SHANK is a moving
        # body (the knee's child, nothing welded to it): nothing to turn it with.
        "point_mass_body.urdf": in_link(
            base,
            "L_SHANK",
            re.search(r"<inertia [^>]*/>", link_block(base, "L_SHANK")).group(0),
            '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>',
        ),
        "nan_mass.urdf": in_link(base, "HEAD", '<mass value="3"/>', '<mass value="NaN"/>'),
        "inf_inertia.urdf": in_link(base, "L_ARM", 'izz="0.00405"', 'izz="inf"'),
        # Joints.
        "nan_joint_origin.urdf": in_joint(base, "R_KNEE", '<origin xyz="0 0 -0.39"', '<origin xyz="0 NaN -0.39"'),
        "unknown_joint_type.urdf": in_joint(base, "L_KNEE", 'type="revolute"', 'type="hinge"'),
        "floating_joint.urdf": in_joint(base, "R_ANKLE_R", 'type="revolute"', 'type="floating"'),
        "zero_axis.urdf": in_joint(base, "L_HIP_R", '<axis xyz="1 0 0"/>', '<axis xyz="0 0 0"/>'),
        "inverted_limits.urdf": in_joint(base, "R_HIP_P", 'lower="-2.094" upper="0.785"', 'lower="0.785" upper="-2.094"'),
        # Tree structure.
        "cycle.urdf": in_joint(base, "CHEST_FIXED", '<parent link="WAIST"/>', '<parent link="HEAD"/>'),
        "two_roots.urdf": replace_once(base, joint_block(base, "HEAD_FIXED"), ""),
        "missing_link.urdf": in_joint(base, "R_KNEE", '<child link="R_SHANK"/>', '<child link="R_SHIN"/>'),
        "two_parents.urdf": in_joint(base, "R_ARM_FIXED", '<child link="R_ARM"/>', '<child link="L_ARM"/>'),
        "duplicate_link.urdf": replace_once(
            base, joint_block(base, "HEAD_FIXED"), joint_block(base, "HEAD_FIXED") + "\n  " + link_block(base, "HEAD")
        ),
        "no_links.urdf": '<?xml version="1.0"?>\n<robot name="empty">\n</robot>\n',
        "right_leg_five_joints.urdf": in_joint(base, "R_KNEE", 'type="revolute"', 'type="fixed"'),
        # Files it refers to.
        # The head's visual and collision sphere replaced by a mesh that is not there.
        "missing_mesh.urdf": replace_once(base, head, head.replace(sphere, '<mesh filename="meshes/head.stl"/>')),
        "unresolvable_package.urdf": replace_once(
            base, head, head.replace(sphere, '<mesh filename="package://sqd_no_such_package/meshes/head.stl"/>')
        ),
        # Not a URDF at all.
        "truncated.urdf": base[: len(base) // 2],
        "not_xml.urdf": "this is not XML { [ < \n",
    }


def mcap_bytes(topic: str, payload: bytes, schema: tuple[str, str, bytes] | None) -> bytes:
    """A small valid MCAP file with one channel on `topic` and one message `payload`."""
    from mcap.writer import Writer

    buf = io.BytesIO()
    w = Writer(buf)
    w.start(profile="", library="sqd corpus")
    schema_id = 0
    if schema is not None:
        schema_id = w.register_schema(name=schema[0], encoding=schema[1], data=schema[2])
    ch = w.register_channel(topic=topic, message_encoding="protobuf" if schema else "json", schema_id=schema_id)
    w.add_message(channel_id=ch, log_time=1_000_000, publish_time=1_000_000, data=payload)
    w.finish()
    return buf.getvalue()


def logs() -> dict[str, bytes]:
    """File name → bytes of every malformed log."""
    rng = random.Random(7)
    foreign = mcap_bytes("/chatter", b'{"data": "hello"}', None)
    # A /joint_states channel whose message is not a foxglove.JointStates protobuf.
    bad_js = mcap_bytes("/joint_states", b"\xff\xff\xff\xff\x0f", ("foxglove.JointStates", "protobuf", b""))
    return {
        "empty.mcap": b"",
        "garbage.mcap": bytes(rng.randrange(256) for _ in range(4096)),
        "magic_only.mcap": b"\x89MCAP0\r\n",
        "foreign_topics.mcap": foreign,
        "undecodable_joint_states.mcap": bad_js,
    }


def fnv1a(data: bytes) -> int:
    """64-bit FNV-1a, the pattern file's checksum."""
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def pattern_body(joint_names: list[str], nodes: int = 3, values: dict[str, list[float]] | None = None,
                 version: int = 1, magic: bytes = b"SQDPAT\0\0", counts: tuple[int, int] | None = None) -> bytes:
    """A spatial pattern file of format version 1 (crates/sqd-sim/src/spatial_pattern.rs), written
    here independently of the Rust writer: header, joint names, 11 f64 arrays, no checksum."""
    nj = len(joint_names)
    dx = 0.001
    arrays = {
        "x": [dx * k for k in range(nodes)],
        "v": [0.005 + 0.01 * k for k in range(nodes)],
        "t": [0.1 * k for k in range(nodes)],
        "px": [0.0] * nodes,
        "py": [0.0] * nodes,
        "q": [0.0] * (nodes * nj),
        "base_position": [0.0, 0.0, 0.8] * nodes,
        "base_orientation": [0.0, 0.0, 0.0, 1.0] * nodes,
        "com": [0.0, 0.0, 0.8] * nodes,
        "leg_points": [0.0] * (nodes * 24),
        "footsteps": [],
    }
    arrays.update(values or {})
    n_nodes, n_feet = counts if counts else (nodes, 0)
    out = bytearray(magic)
    out += struct.pack("<IIII", version, n_nodes, nj, n_feet)
    out += struct.pack("<dd", dx, 0.8)
    for name in joint_names:
        out += struct.pack("<I", len(name)) + name.encode()
    for a in arrays.values():
        out += struct.pack(f"<{len(a)}d", *a)
    return bytes(out)


def sealed(body: bytes) -> bytes:
    """`body` followed by its checksum."""
    return body + struct.pack("<Q", fnv1a(body))


def patterns(joint_names: list[str]) -> dict[str, bytes]:
    """File name → bytes of every malformed pattern file (plus one valid control file)."""
    good = sealed(pattern_body(joint_names))
    corrupt = bytearray(good)
    corrupt[len(good) // 2] ^= 0x01
    return {
        "valid.sqdpat": good,
        "wrong_magic.sqdpat": sealed(pattern_body(joint_names, magic=b"SQDPAX\0\0")),
        "wrong_version.sqdpat": sealed(pattern_body(joint_names, version=99)),
        "truncated.sqdpat": good[: len(good) - 100],
        "header_only.sqdpat": good[:20],
        "bad_checksum.sqdpat": bytes(corrupt),
        "trailing_bytes.sqdpat": good + b"\0" * 16,
        "nan_speed.sqdpat": sealed(pattern_body(joint_names, values={"v": [0.005, math.nan, 0.02]})),
        "huge_node_count.sqdpat": sealed(pattern_body(joint_names, counts=(0xFFFFFFFF, 0))),
        "other_robot.sqdpat": sealed(pattern_body([f"OTHER_JOINT_{i}" for i in range(len(joint_names))])),
    }


def main() -> None:
    base = BUILTIN.read_text()
    (HERE / "urdf").mkdir(exist_ok=True)
    (HERE / "log").mkdir(exist_ok=True)
    for name, text in urdfs(base).items():
        (HERE / "urdf" / name).write_text(text)
    for name, data in logs().items():
        (HERE / "log" / name).write_bytes(data)
    (HERE / "pattern").mkdir(exist_ok=True)
    # The built-in robot's movable joints, in URDF order.
    joints = re.findall(r'<joint name="([^"]+)" type="(?:revolute|continuous|prismatic)"', base)
    for name, data in patterns(joints).items():
        (HERE / "pattern" / name).write_bytes(data)


if __name__ == "__main__":
    main()
