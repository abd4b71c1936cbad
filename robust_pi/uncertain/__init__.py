"""The uncertain heading plant: parameters, LFT (continuous and discrete), proven cover, identification.

Public API (see each module's docstring for the math):

* ``UncertainParameter`` (plant/parameters.py): p = centre + scale*delta, |delta| <= 1.
* ``UncertainHeadingPlant`` (plant/heading.py): k e^{-sT}/(s(tau s+1)) as an LFT; ``lft()``, ``blocks``,
  ``nominal()``, ``at(...)``, ``closed(...)`` (complex Delta_c), ``corners()``, ``discrete(Tc)``.
* ``DiscreteUncertainHeadingPlant`` (plant/discrete.py): exact ZOH, integer-sample delay, the same API.
* ``ContinuousWeight`` / ``DiscreteWeight`` (weighting/weights.py): the weights W_m.
* ``Envelope``, ``CoverProof``, ``prove_continuous_cover`` (weighting/cover.py): exact proof of the cover;
  for discrete plants ``plant.cover.sampled_data_status`` / ``sampled_data_pieces`` /
  ``fully_proven`` say where the exact sampled-data error is rigorously covered (proofs/sampled_proof.py);
  ``design_continuous_weight`` / ``design_discrete_weight`` (weighting/design.py).
* ``identify_heading_ranges(scenario, *, runs, seed, corners) -> IdentifiedRanges``,
  ``build_uncertain_plant(scenario, ranges) -> UncertainHeadingPlant``,
  ``identified_plant(scenario, *, runs, seed, corners)`` (identification/identify.py): ranges identified on the slip plant.
* ``identification_document(ranges, calibrate(ranges))`` (summary.py, robust-pi/uncertain-plant@1)
  and ``load_uncertain_plant(path)`` (plant_file.py; re-proves the cover on load).
"""

from robust_pi.uncertain.weighting.cover import CoverProof, CoverStatus, Envelope, prove_continuous_cover
from robust_pi.uncertain.weighting.design import design_continuous_weight, design_discrete_weight
from robust_pi.uncertain.plant.discrete import DiscreteUncertainHeadingPlant, discrete_heading_model
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant, heading_model
from robust_pi.uncertain.identification.identify import (Calibration, IdentifiedRanges, build_uncertain_plant, calibrate,
                                          identified_plant, identify_heading_ranges)
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.plant_file import load_uncertain_plant
from robust_pi.uncertain.summary import identification_document
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight

__all__ = [
    "Calibration",
    "ContinuousWeight",
    "CoverProof",
    "CoverStatus",
    "DiscreteUncertainHeadingPlant",
    "DiscreteWeight",
    "Envelope",
    "IdentifiedRanges",
    "UncertainHeadingPlant",
    "UncertainParameter",
    "build_uncertain_plant",
    "calibrate",
    "design_continuous_weight",
    "design_discrete_weight",
    "discrete_heading_model",
    "heading_model",
    "identification_document",
    "identified_plant",
    "identify_heading_ranges",
    "load_uncertain_plant",
    "prove_continuous_cover",
]
