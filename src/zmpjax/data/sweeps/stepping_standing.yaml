# The standing robot with step adjustment against Koolen et al. 2012's N-step
# capturability (issue 32): standing on one foot (no walk), pushed forward and backward,
# its robustness column is d_N / r, d_0 = r, d_N = (d_{N-1} - r + l_max) e^{-w dt_s} + r
# (zmpjax.control.capturability), reached within 1 % at the 1 ms step (the sampled ZMP
# lies a little above; tests/test_stepping.py). Three (z_c, l_max, dt_s) of its tests.
# The report part "how much stepping buys" compares the column with the closed form.
name: stepping_standing
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed: {n_steps: 0, accel_step_time: 0.0, stop_step_time: 0.0, settle_time: 3.0,
        robustness_tol: 0.0001}
grid:
  max_steps: {values: [0, 1, 2, 3]}   # static: one compiled program per value
zip:
  - {com_height: [0.8, 0.5, 0.9], max_step_length: [0.4, 0.25, 0.6], min_step_time: [0.3, 0.5, 0.2]}
chunk: 4
