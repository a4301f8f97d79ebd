# Thesis Fig. 2.9b: z_c 0.5 m, f_DS 50 %, d_S 0.3 m, T_S 1 s, no acceleration
# and stopping steps. Run: zmpjax simulate configs/fig_2_9b.yaml
model: {com_height: 0.5}
gait: {step_size: 0.3, step_time: 1.0, double_support: 0.5, accel_step_time: 0.0, stop_step_time: 0.0}
