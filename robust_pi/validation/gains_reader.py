"""Former import path of the gains@1 reader, which lives beside its writer: ``robust_pi.export.gains_reader``."""

from robust_pi.export.gains_reader import FixedGains, read_gains

__all__ = ["FixedGains", "read_gains"]
