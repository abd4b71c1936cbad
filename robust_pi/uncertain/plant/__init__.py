"""The uncertain heading plant as an LFT: uncertain parameters, the continuous plant, its exact ZOH
discretisation with the rate-additive error measure, the rational pole map, the upper LFT."""
