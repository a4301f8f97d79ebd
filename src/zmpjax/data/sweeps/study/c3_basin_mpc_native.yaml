# The 101 x 101 MPC basin of sweeps/four_link_basin_mpc.yaml with the compiled QP backend
# (mpc_qp_backend: native: zmpjax/control/qp/native_dual.cc and the condensing of
# zmpjax/control/mpc_native.cc; needs a C++ compiler). 2026-12-15 on 2 idle cores through
# the CLI: 50 s wall (dual: 2 min 34 s, run after it); stable, end_ok and cart_* equal to the
# dual backend's on all 10,201 starts, qp_ok on all but one start that falls with both, the
# ZMP margins of the stable runs within 2e-13 m (benchmarks/RESULTS.md, issue 14, session 9).
name: c3_basin_mpc_native
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0, mpc_qp_backend: native}
grid:
  x0: {linspace: [-0.22, 0.36, 101]}
  v0: {linspace: [-1.4, 1.4, 101]}
chunk: 1024
