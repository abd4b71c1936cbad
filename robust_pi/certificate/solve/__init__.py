"""What produces certificates: the (G)KYP LMIs solved with cvxpy + Clarabel, rounded, re-proven.

certificate.py assembles and re-checks a certificate (``certify_all_frequencies``: one KYP piece,
or given GKYP intervals); cover.py searches an adaptive cover of GKYP pieces (``certify_cover``);
piece.py solves one piece (kyp.py builds the LMI; balance.py and io_scaling.py condition it);
pointwise.py is the frequency-wise LMI that stops a hopeless search; quadratic.py finds a common
Lyapunov matrix. Every result is re-proven by robust_pi.certificate.check before it is returned;
the solver is never trusted for validity.
"""
