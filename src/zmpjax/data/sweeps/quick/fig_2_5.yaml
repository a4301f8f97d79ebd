# Quick (coarser) variant of ../fig_2_5.yaml for zmpjax reproduce --quick.
# Thesis Fig. 2.5: largest admissible single-support impulse vs CoM height
# and support polygon size, closed form and simulation (bisection).
name: fig_2_5_quick
scenario: cart_single_support
config: ../../configs/atlas_cart.yaml
grid:
  com_height: {linspace: [0.5, 0.9, 5]}
  support_polygon: {linspace: [0.1, 0.4, 4]}
chunk: 20
