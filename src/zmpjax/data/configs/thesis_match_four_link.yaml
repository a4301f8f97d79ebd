# Thesis-matching variant of the four-link robot (docs/thesis_match.md, "Chapter 3").
# The four-link defaults (zmpjax/models/four_link.py, zmpjax/control/{mfc,atr,mpc}.py)
# with ONE change:
#   impulse_point: torso -> com   (where the push of Fig. 3.8 hits)
# Why: the thesis applies its impulse "on the center of body (CoB)"; appendix C writes
# the Jacobian at the torso CoM (J_c3, eq. C.13), our default. A push there gives the
# ankle ~16 % more angular momentum (-p y_torso) than a push of the same size on the
# whole-body CoM (-p y_CoM), the point-mass push the cart-on-table line of Fig. 3.8a
# assumes. Pushed on the whole-body CoM, the chapter-3 screen gives every Fig. 3.8
# statement at once: MPC 1.10-1.18x the cart line at every CoM height, ATR and MPC
# survive 35 kg m/s (ATR at 0.55-0.65 m), MPC/ATR 1.18-1.25, ATR/MFC 4.0-5.0x, with
# the thesis's t_crit 0.03 s and our MPC weights (sweeps/study/c3_impulse_point.yaml).
# The basin test (Fig. 3.7) and the tracking runs (Fig. 3.5b) have no impulse: the
# variant leaves them as they are.
impulse:
  impulse_point: com       # torso (appendix C, default) | com (whole-body CoM)
