"""Validation on the nonlinear slip plant: running manoeuvres for a gain set, metrics documents,
traces, plots, the check of each scenario's nominal heading model against the plant, named corners
of a scenario's parameter box (corner.py) and the outcome of gain sets on the slip manoeuvres and
the heavy / slow-wheel corner (outcome.py, outcome_report.py)."""
