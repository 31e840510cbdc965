"""Multi-axis dead-band controller, co-ordinate transformations and describing-function
stability analysis (thesis ch. 4).
"""
