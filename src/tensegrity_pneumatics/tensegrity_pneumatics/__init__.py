"""Pneumatic artificial muscle, valve and supply-line models, force lookup table and node
(thesis ch. 6).
"""
