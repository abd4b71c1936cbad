"""Formulations: what is asked of the heading PI, as data (``loader.py`` reads and checks a
``robust-pi/formulation@1`` TOML file into a typed ``Formulation``)."""

from robust_pi.formulation.loader import (Formulation, default_formulation_path, load_formulation,
                                          parse_formulation)

__all__ = ["Formulation", "default_formulation_path", "load_formulation", "parse_formulation"]
