"""Structured μ-synthesis of the heading PI: generalised plant, D-K iteration, certification of the gains.

``robust_pi.tuning.formulation`` is the former import path of ``robust_pi.formulation.loader`` and
stays importable as an alias of it."""

import sys

from robust_pi.formulation import loader as _formulation_loader

sys.modules.setdefault("robust_pi.tuning.formulation", _formulation_loader)
