"""What a tune run writes for the engineer: report.md and plots/*.png, rendered from its typed outcome.

tune.py (report.md of a structured-PI tune: summary, proof, validation, margins) with
tune_summary.py (what to flash, what it beats and risks) and tune_plots.py (plots/*.png);
front.py (the launch-vs-margin section and plots/front.png); full_order.py (report.md and plots of
a full-order tune); cover_words.py (the sentence on the weight's cover of the sampled plant).
"""
