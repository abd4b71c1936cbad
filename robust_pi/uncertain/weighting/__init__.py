"""The uncertainty set's weights: first-order W_m and W_d, their design, the exact cover proofs, the
lag-shaped rate-additive weight and the partition of the set into cells."""
