"""Identification of the heading plant: experiments on the nonlinear slip plant (runs, corners,
traction screening, per-run fits, the identified ranges) and from a recorded log (reader, fit,
linear regime, the heading-model@1 document); membership of measured responses in the family."""
