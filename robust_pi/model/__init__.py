"""Robot model: Mecanum kinematics, the nonlinear wheel-slip plant engine, sensors and firmware loops.

Public entry points: ``robust_pi.model.params`` (the engine's inputs), ``robust_pi.model.kinematics``
(J and its pseudo-inverse), ``robust_pi.model.experiments`` (simulate, open_loop_yaw_experiment,
metrics) and ``robust_pi.model.lti`` (optional firmware stages: a heading filter F(z) on the yaw-rate
correction, a state-space heading controller K(z); FirmwareParams.heading_filter / heading_controller).
"""
