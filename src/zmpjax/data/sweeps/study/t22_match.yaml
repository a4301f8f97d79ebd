# Thesis-match study, Table 2.2 check of the thesis-matching variant
# (configs/thesis_match.yaml: preview_R 3e-3). Coarse grid around the
# thesis's bounds (z_c 0.5-0.9 m, d_S <= 0.45 m, T_S >= 0.5 s,
# f_DS 40-80 %, speed <= 2.5 km/h) with one step beyond each.
name: t22_match
scenario: cart_walking
config: ../../configs/thesis_match.yaml
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
  double_support: {values: [0.2, 0.3, 0.4, 0.5, 0.8, 0.9]}
