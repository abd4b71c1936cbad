"""Structured μ-synthesis of the heading PI: the uncertain loop's grid data, D-K iteration, the
performance-level search, certification of the gains and the tune run's typed outcome (its report: robust_pi.report)."""
