"""The arm section of ``varistiff reproduce``: its claims hold with their margins, and the
animation is a real multi-frame GIF."""

from __future__ import annotations

import math

import pytest
from varistiff.paper import arm, arm_sampling


@pytest.mark.parametrize(
    "scenario", [arm.point_to_point, arm.impact, arm.coupling, arm_sampling.sampling]
)
def test_arm_claims_are_reproduced(scenario):
    out = scenario()
    assert out.claims and out.figures
    for c in out.claims:
        assert c.reproduced, c.measured


def test_modal_damping_along_the_moves_is_the_target_and_decentralised_is_lower():
    m = arm.point_to_point().metrics
    for key, v in m.items():
        if key.endswith(" modal"):
            assert abs(v["min_damping"] - 1 / math.sqrt(2)) < 1e-6, key
            assert v["completed"] == 1.0
        if key.endswith(" state-feedback"):
            assert v["min_damping"] < 0.7, key
    # the 1 kHz rate: arm7's stiff sampled loop is unstable under the continuous designs
    # (arm_sampling.py shows the sampling-aware design), planar_2r's is not
    for controller in ("modal", "state-feedback"):
        assert m[f"arm7 100% {controller}"]["min_sampled_damping_1khz"] < 0.0
        assert m[f"planar_2r 100% {controller}"]["min_sampled_damping_1khz"] > 0.0


def test_animation_is_a_gif_with_frames(tmp_path):
    from PIL import Image

    path = arm.animation(tmp_path)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames > 25  # 51 frames, some identical ones merged
