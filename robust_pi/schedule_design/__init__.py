"""Design, frozen-point certification and validation of a heading gain schedule (formulation kind
``"scheduled"``): the effective-gain sector of each node (sector.py), the per-node certificates
(cells.py), the schedule run of ``robust-pi tune`` (run.py) and its report (report.py)."""
