"""Write ``resources/urdf/go1.urdf`` and ``resources/urdf/skateboard.urdf``.

Every figure comes from ``shared/go1_facts.md`` (the Go1 description used by the
legged_gym family, and the PAPL paper, Sec. III and IV-D).  Collision shapes are
primitives only (boxes, cylinders, spheres): PyBullet is fastest with them and
no meshes are needed.  Run ``python -m papl.assets.build_urdf`` to regenerate;
``tests/test_urdf.py`` checks that the committed files equal this output.
"""
from __future__ import annotations

import argparse
import math
import os

URDF_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "resources", "urdf")

# ----------------------------------------------------------------------------- Go1
LEGS = ("FR", "FL", "RR", "RL")          # joint order of the legged_gym family
GO1 = dict(
    trunk_box=(0.3762, 0.0935, 0.114), trunk_mass=4.8,
    trunk_com=(0.011611, 0.004437, 0.000108),
    trunk_inertia=dict(ixx=0.016130741919, iyy=0.036507810812, izz=0.044693872053,
                       ixy=0.000593180607, ixz=7.324662e-06, iyz=2.0969537e-05),
    hip_offset=(0.1881, 0.04675), hip_range=(-0.802851455917, 0.802851455917),
    hip_mass=0.510299, hip_com=(0.00541, 0.00074, 6e-06),
    hip_inertia=dict(ixx=0.00030528937, iyy=0.000590894859, izz=0.000396594572),
    hip_cyl=(0.046, 0.04, 0.045),
    thigh_offset=0.08, thigh_range=(-1.0471975512, 4.18879020479),
    thigh_mass=0.898919, thigh_com=(-0.003468, 0.018947, -0.032736),
    thigh_inertia=dict(ixx=0.005395867678, iyy=0.005142451046, izz=0.00102478732, ixz=0.000337529085),
    thigh_box=(0.213, 0.0245, 0.034), link_length=0.213,
    calf_range=(-2.69653369433, -0.916297857297),
    calf_mass=0.158015, calf_com=(0.006286, 0.001307, -0.122269),
    calf_inertia=dict(ixx=0.003607648222, iyy=0.003626771492, izz=3.5148003e-05, ixz=-0.000132778525),
    calf_box=(0.213, 0.016, 0.016),
    foot_radius=0.02, foot_mass=0.06, foot_inertia=9.6e-06,
    torque_limit=33.5, hip_speed=30.0, leg_speed=28.0,
)

# --------------------------------------------------------------------- skateboard
# Overall 0.69 x 0.27 x 0.13 m (ground to deck top), wheelbase 0.43 m, deck 4.0 kg
# nominal (paper Sec. IV-D).  The rest is our choice, stated here:
BOARD = dict(
    deck_size=(0.69, 0.27, 0.015),   # deck D: a box, 15 mm thick (a 7-ply deck is 12-15 mm)
    deck_mass=4.0,
    deck_top=0.13,                   # ground to deck top
    wheelbase=0.43,
    wheel_radius=0.028,              # a 56 mm street wheel (go1_facts: 0.026 ... 0.03)
    wheel_width=0.032,               # inertia of a 32 mm wide urethane wheel; the collision shape is a
                                     # sphere of the wheel radius: PyBullet's sphere-plane contact rolls
                                     # without the engine losses its cylinder contact shows (docs/physics.md)
    wheel_mass=0.1,
    wheel_track=0.22,                # wheel centre to wheel centre: the wheels stay under the 0.27 deck
    pivot_height=0.07,               # deck roll axis above the ground: the truck pivot, between axle and deck
    frame_mass=0.2,                  # frame S: baseplates and kingpins, no collision shape
    axle_mass=0.3,                   # each truck hanger and axle (no collision shape)
    roll_limit=math.radians(20.0),   # wheel-bite limit of the deck roll psi_D
    yaw_limit=math.radians(25.0),    # limit of the axle yaw delta_i
    deck_rgba=(1.0, 0.0, 1.0, 1.0),  # magenta: no other object in the scene has it (HSV hue 300 deg)
)


def _f(x: float) -> str:
    return f"{x:.9g}"


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _inertial(mass, com, ixx, iyy, izz, ixy=0.0, ixz=0.0, iyz=0.0) -> str:
    return (f'    <inertial>\n      <origin xyz="{_v(*com)}" rpy="0 0 0"/>\n      <mass value="{_f(mass)}"/>\n'
            f'      <inertia ixx="{_f(ixx)}" ixy="{_f(ixy)}" ixz="{_f(ixz)}" iyy="{_f(iyy)}" iyz="{_f(iyz)}" izz="{_f(izz)}"/>\n'
            f'    </inertial>\n')


def _shape(kind: str, geom: str, xyz=(0, 0, 0), rpy=(0, 0, 0), rgba=None) -> str:
    mat = ""
    if rgba is not None:
        mat = f'      <material name="c{_v(*rgba).replace(" ", "_")}"><color rgba="{_v(*rgba)}"/></material>\n'
    return (f'    <{kind}>\n      <origin xyz="{_v(*xyz)}" rpy="{_v(*rpy)}"/>\n'
            f'      <geometry>{geom}</geometry>\n{mat}    </{kind}>\n')


def _both(geom: str, xyz=(0, 0, 0), rpy=(0, 0, 0), rgba=(0.3, 0.3, 0.3, 1.0)) -> str:
    return _shape("visual", geom, xyz, rpy, rgba) + _shape("collision", geom, xyz, rpy)


def _joint(name, kind, parent, child, xyz, axis=None, limit=None) -> str:
    s = f'  <joint name="{name}" type="{kind}">\n    <origin xyz="{_v(*xyz)}" rpy="0 0 0"/>\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    if axis is not None:
        s += f'    <axis xyz="{_v(*axis)}"/>\n'
    if limit is not None:
        lo, hi, effort, vel = limit
        s += f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(effort)}" velocity="{_f(vel)}"/>\n'
    return s + "  </joint>\n"


def go1_urdf() -> str:
    g = GO1
    out = ['<?xml version="1.0"?>\n<!-- Generated by papl/assets/build_urdf.py from shared/go1_facts.md. Do not edit. -->\n',
           '<robot name="go1">\n']
    box = lambda s: f'<box size="{_v(*s)}"/>'
    out.append('  <link name="trunk">\n' + _inertial(g["trunk_mass"], g["trunk_com"], **g["trunk_inertia"])
               + _both(box(g["trunk_box"]), rgba=(0.15, 0.15, 0.15, 1.0)) + '  </link>\n')
    L = g["link_length"]
    for leg in LEGS:
        front = leg[0] == "F"
        left = leg[1] == "L"
        sx, sy = (1.0 if front else -1.0), (1.0 if left else -1.0)
        hip_com = (-sx * g["hip_com"][0], -sy * g["hip_com"][1], g["hip_com"][2])
        r, length, cy = g["hip_cyl"]
        out.append(f'  <link name="{leg}_hip">\n' + _inertial(g["hip_mass"], hip_com, **g["hip_inertia"])
                   + _both(f'<cylinder radius="{_f(r)}" length="{_f(length)}"/>', xyz=(0, sy * cy, 0),
                           rpy=(math.pi / 2, 0, 0)) + '  </link>\n')
        out.append(_joint(f"{leg}_hip_joint", "revolute", "trunk", f"{leg}_hip",
                          (sx * g["hip_offset"][0], sy * g["hip_offset"][1], 0.0), (1, 0, 0),
                          (*g["hip_range"], g["torque_limit"], g["hip_speed"])))
        th_com = (g["thigh_com"][0], -sy * g["thigh_com"][1], g["thigh_com"][2])
        out.append(f'  <link name="{leg}_thigh">\n' + _inertial(g["thigh_mass"], th_com, **g["thigh_inertia"])
                   + _both(box(g["thigh_box"]), xyz=(0, 0, -L / 2), rpy=(0, math.pi / 2, 0)) + '  </link>\n')
        out.append(_joint(f"{leg}_thigh_joint", "revolute", f"{leg}_hip", f"{leg}_thigh",
                          (0.0, sy * g["thigh_offset"], 0.0), (0, 1, 0),
                          (*g["thigh_range"], g["torque_limit"], g["leg_speed"])))
        out.append(f'  <link name="{leg}_calf">\n' + _inertial(g["calf_mass"], g["calf_com"], **g["calf_inertia"])
                   + _both(box(g["calf_box"]), xyz=(0, 0, -L / 2), rpy=(0, math.pi / 2, 0)) + '  </link>\n')
        out.append(_joint(f"{leg}_calf_joint", "revolute", f"{leg}_thigh", f"{leg}_calf", (0.0, 0.0, -L),
                          (0, 1, 0), (*g["calf_range"], g["torque_limit"], g["leg_speed"])))
        fi = g["foot_inertia"]
        out.append(f'  <link name="{leg}_foot">\n' + _inertial(g["foot_mass"], (0, 0, 0), fi, fi, fi)
                   + _both(f'<sphere radius="{_f(g["foot_radius"])}"/>', rgba=(0.05, 0.05, 0.05, 1.0))
                   + '  </link>\n')
        out.append(_joint(f"{leg}_foot_fixed", "fixed", f"{leg}_calf", f"{leg}_foot", (0.0, 0.0, -L)))
    out.append('</robot>\n')
    return "".join(out)


def _box_inertia(m, sx, sy, sz):
    return dict(ixx=m * (sy ** 2 + sz ** 2) / 12, iyy=m * (sx ** 2 + sz ** 2) / 12, izz=m * (sx ** 2 + sy ** 2) / 12)


def skateboard_urdf() -> str:
    """Kinematic tree of the paper's Fig. 2: frame S (base) -> deck D (roll psi_D about S's x),
    S -> front/rear axle (yaw delta_F, delta_R about S's z), axle -> left/right wheel (continuous).

    S sits at axle height (z = wheel radius above the ground) in the board's centre, x forward,
    y to the left, z up.  It has no collision shape: only the deck and the wheels touch anything.
    """
    b = BOARD
    r, w = b["wheel_radius"], b["wheel_width"]
    dx, dy, dz = b["deck_size"]
    pivot = b["pivot_height"] - r                       # roll axis above S's origin
    deck_centre = b["deck_top"] - dz / 2 - b["pivot_height"]   # deck box centre above the roll axis
    out = ['<?xml version="1.0"?>\n<!-- Generated by papl/assets/build_urdf.py from shared/go1_facts.md. Do not edit. -->\n',
           '<robot name="skateboard">\n']
    out.append('  <link name="skate_frame">\n'
               + _inertial(b["frame_mass"], (0, 0, 0), **_box_inertia(b["frame_mass"], 0.3, 0.1, 0.04)) + '  </link>\n')
    out.append('  <link name="deck">\n'
               + _inertial(b["deck_mass"], (0, 0, deck_centre), **_box_inertia(b["deck_mass"], dx, dy, dz))
               + _both(f'<box size="{_v(dx, dy, dz)}"/>', xyz=(0, 0, deck_centre), rgba=b["deck_rgba"]) + '  </link>\n')
    out.append(_joint("deck_roll", "revolute", "skate_frame", "deck", (0, 0, pivot), (1, 0, 0),
                      (-b["roll_limit"], b["roll_limit"], 200.0, 20.0)))
    wi = dict(ixx=b["wheel_mass"] * (3 * r * r + w * w) / 12, iyy=b["wheel_mass"] * r * r / 2,
              izz=b["wheel_mass"] * (3 * r * r + w * w) / 12)
    for axle, sx in (("front", 1.0), ("rear", -1.0)):
        out.append(f'  <link name="{axle}_axle">\n'
                   + _inertial(b["axle_mass"], (0, 0, 0), **_box_inertia(b["axle_mass"], 0.03, b["wheel_track"], 0.03))
                   + _shape("visual", f'<box size="{_v(0.03, b["wheel_track"], 0.03)}"/>', rgba=(0.7, 0.7, 0.7, 1.0))
                   + '  </link>\n')
        out.append(_joint(f"{axle}_axle_yaw", "revolute", "skate_frame", f"{axle}_axle",
                          (sx * b["wheelbase"] / 2, 0, 0), (0, 0, 1),
                          (-b["yaw_limit"], b["yaw_limit"], 200.0, 20.0)))
        for side, sy in (("left", 1.0), ("right", -1.0)):
            name = f"{axle}_{side}_wheel"
            out.append(f'  <link name="{name}">\n' + _inertial(b["wheel_mass"], (0, 0, 0), **wi)
                       + _both(f'<sphere radius="{_f(r)}"/>',
                               rgba=(0.95, 0.95, 0.85, 1.0)) + '  </link>\n')
            s = f'  <joint name="{name}_joint" type="continuous">\n    <origin xyz="{_v(0, sy * b["wheel_track"] / 2, 0)}" rpy="0 0 0"/>\n'
            s += f'    <parent link="{axle}_axle"/>\n    <child link="{name}"/>\n    <axis xyz="0 1 0"/>\n'
            s += '    <limit effort="100" velocity="1000"/>\n  </joint>\n'
            out.append(s)
    out.append('</robot>\n')
    return "".join(out)


def write_all(directory: str = URDF_DIR) -> list[str]:
    os.makedirs(directory, exist_ok=True)
    paths = []
    for name, text in (("go1.urdf", go1_urdf()), ("skateboard.urdf", skateboard_urdf())):
        path = os.path.join(directory, name)
        with open(path, "w") as fh:
            fh.write(text)
        paths.append(path)
    return paths


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", default=URDF_DIR)
    for path in write_all(p.parse_args().out):
        print(path)
