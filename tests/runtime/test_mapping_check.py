"""The chain's guard on a mapping: one that folds the operator's workspace is refused unless
allowed (3.5)."""

from __future__ import annotations

import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.errors import FitError
from teleoplab.mapping import CartesianScaling, CartesianScalingParams, VariableSimilarity
from teleoplab.mapping.params import VariableSimilarityParams
from teleoplab.runtime.mapping_check import check_mapping_one_to_one, fold_reason

HUMAN_ARM_M = 0.62


def test_a_folding_mapping_is_refused_unless_allowed() -> None:
    # the scale plane crosses zero inside the workspace: the map folds over there
    folding = VariableSimilarity.from_params(
        VariableSimilarityParams(
            a_s_per_m=-5.0,
            b_s_per_m=0.0,
            c_s=1.5,
            a_theta_rad_per_m=0.0,
            b_theta_rad_per_m=0.0,
            c_theta_rad=0.0,
            a_gx=0.0,
            b_gx=0.0,
            c_gx_m=0.0,
            a_gy=0.0,
            b_gy=0.0,
            c_gy_m=0.2,
        )
    )
    assert fold_reason(folding, HUMAN_ARM_M)
    with pytest.raises(FitError, match="folds"):
        check_mapping_one_to_one(folding, HUMAN_ARM_M, allow_fold=False)
    check_mapping_one_to_one(folding, HUMAN_ARM_M, allow_fold=True)
    scale = PR2_RIGHT_ARM.reach_m / HUMAN_ARM_M
    cartesian = CartesianScaling.from_params(
        CartesianScalingParams(
            scale=scale,
            offset_x_m=0.0,
            offset_y_m=0.1,
            human_arm_length_m=HUMAN_ARM_M,
            robot_arm_length_m=PR2_RIGHT_ARM.reach_m,
        )
    )
    assert fold_reason(cartesian, HUMAN_ARM_M) == ""
    check_mapping_one_to_one(cartesian, HUMAN_ARM_M, allow_fold=False)
