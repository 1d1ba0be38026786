"""A one-link robot whose link has the joint's own link inertia J_q about the axis, with
mass ``m`` (kg) and its centre ``com`` (m) below the axis: the single joint as a robot."""

from __future__ import annotations

from pathlib import Path

import varistiff as vs


def one_link_robot(tmp_path: Path, joint: vs.Joint, m: float = 1.0, com: float = 0.3) -> vs.Robot:
    """The robot of ``joint`` on that link, from a URDF written to ``tmp_path``."""
    urdf = tmp_path / "one.urdf"
    i_c = joint.J_q - m * com * com
    urdf.write_text(f"""<robot name="one"><link name="base"/>
      <link name="arm"><inertial><origin xyz="0 0 {-com}"/><mass value="{m}"/>
      <inertia ixx="{i_c}" ixy="0" ixz="0" iyy="{i_c}" iyz="0" izz="{i_c}"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 1 0"/></joint></robot>""")
    return vs.Robot.from_urdf(urdf, joints=joint)
