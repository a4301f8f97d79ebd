# Tiny variant of ../quick/fig_2_5.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/atlas_cart.yaml
grid:
  com_height:
    linspace: [0.5, 0.9, 2]
  support_polygon:
    linspace: [0.1, 0.4, 2]
name: fig_2_5_tiny
scenario: cart_single_support
