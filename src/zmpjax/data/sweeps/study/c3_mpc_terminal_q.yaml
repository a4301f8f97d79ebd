# Chapter-3 screen (issue 17 item 1): eq. 3.17 read literally (no terminal weight beyond
# Q, mpc_terminal q) — does a longer horizon or sample time (N T_s up to 1.6 s) stabilise
# the loop above 0.8 m without the DARE terminal weight? Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_terminal_q mpc_horizon
name: c3_mpc_terminal_q
scenario: four_link_max_impulse
fixed: {controller: mpc, direction: 1, impulse_max: 80.0, resolution: 0.5, mpc_terminal: q}
grid:
  com_height: {values: [0.7, 0.8, 0.85]}
  mpc_ts: {values: [0.02, 0.04]}
  mpc_horizon: {values: [15, 25, 40]}
chunk: 64
