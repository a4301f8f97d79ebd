# Beyond the thesis (issue 8 item 3): the frontal plane. Both planes' walking
# push tests (cart_walking_3d: sagittal d_S 0.3 m and lateral step width w with
# the same gait timing) over step width x step time, per CoM height, for
# Kajita's standard preview tuning (R 1e-6, our default) and the
# thesis-matching one (R 3e-3, docs/thesis_match.md). f_DS 0.5.
name: frontal_map
scenario: cart_walking_3d
config: ../configs/atlas_cart.yaml
fixed: {double_support: 0.5}
grid:
  preview_R: {values: [1.0e-6, 3.0e-3]}
  com_height: {values: [0.5, 0.9]}
  step_width: {range: [0.14, 0.40, 0.02]}
  step_time: {range: [0.4, 2.0, 0.1]}
chunk: 64
