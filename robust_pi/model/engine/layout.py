"""Index layout of the engine's flat arrays (shared by the numba kernels and the packer).

State y (14): world position X, Y (m), heading psi (rad), wheel angles theta_1..4 (rad), then the
velocity block v = [v_x, v_y, w_z, w_1..w_4] (body frame m/s, rad/s; wheel speeds rad/s).

Parameter row (one per run): the PlantParams, SensorParams and FirmwareParams numbers below.
Hold vector (constant over a control period, ZOH): motor voltages, normal-load factors and the
body acceleration used for load transfer.
Output channels: one row per control step, recorded at t_k = k T_c before the step.
"""

# state
X, Y, PSI, TH0, VX, VY, WZ, W0 = 0, 1, 2, 3, 7, 8, 9, 10
NSTATE = 14
NVEL = 7  # velocity block y[VX:]

# parameter row
(MASS, INERTIA, R, A, B, H, CX, CY, WARP, JW, KE, RES, ETA, TAUC, BV, VBAT, LEVELS, CPR, MU0,
 MURR, VS, OMEPS, G,
 GND, GBIAS, GSCALE, GLAT, GWALK,
 TC, KPW, KIW, PWMCLAMP, HKP, HKI, HCLAMP,
 GTAUF) = range(36)
NPAR = 36  # GTAUF: time constant of the gyro's low-pass filter, 1/(2 pi bandwidth) s (0: none)

# hold vector: V_0..3, load factor 0..3, a_x, a_y
HV0, HN0, HAX, HAY = 0, 4, 8, 9
NHOLD = 10

# firmware state: heading value, heading e_prev, pwm value 0..3, speed e_prev 0..3,
# encoder counts_prev 0..3, integrated yaw, gyro bias drift (random-walk part), previous linear
# output of a state-space heading controller (firmware.heading_ss), heading loop started (0 before
# its first call: e_prev is then taken from the first measurement), the gyro's low-pass-filtered
# yaw rate (sensors.dlpf_step; advanced with the plant at every integrator step)
FVAL, FEPREV, FPWM0, FWEPREV0, FCNT0, FYAW, FBIAS, FKPREV, FHSTART = 0, 1, 2, 6, 10, 14, 15, 16, 17
FGYRO = 18
NFW = 19

# LTI stage state rows (lti.py): heading filter state / scratch, heading controller state / scratch
LFX, LFT, LKX, LKT = 0, 1, 2, 3
NLTI = 4

# noise draws per control step: gyro white noise, bias-walk increment
NWHITE, NWALK = 0, 1
NNOISE = 2

# output channels
(OX, OY, OPSI, OPSIM, OWZ, OW0) = (0, 1, 2, 3, 4, 5)
OD0, OU, OVX, OVY = 9, 13, 14, 15
NOUT = 16
# flag channels
FPWMSAT, FHSAT = 0, 1
NFLAG = 2
