# @package _global_
# The paper's Heal table: SnapNet trained on the FR3-like robot only and streamed over
# every Heal-like trial (cross-robot split), per-part detection rate and overall recall.
#   snapfit bench -m table=detection_heal
defaults:
  - override /model: snapnet
  - override /modality: joint_velocity
  - override /protocol: segmented
  - override /split: cross_robot
  - _self_
# with dataset=null: the preset's FR3-like synthesis plus bench.heal Heal-like trials
robots: [fr3, heal]
hydra:
  sweeper:
    params:
      model: snapnet
