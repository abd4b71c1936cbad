"""The project's two quasi-Newton drivers, one per kind of objective (docs/architecture.md §optimisers):
``batched_bfgs`` (Armijo backtracking, one problem per row of a batch) for the smoothed D and D-G
bounds of ``robust_pi.mu``, and ``nonsmooth_bfgs`` (weak Wolfe line search, gradient-sampling stop;
Lewis & Overton) for the nonsmooth peak-over-frequency objectives of the K step and ``hinfstruct``."""
