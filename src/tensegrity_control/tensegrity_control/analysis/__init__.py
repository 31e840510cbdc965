"""Analysis of the loop: the describing function (thesis 4.4), relay simulations, axis
identification, response metrics, stability figures, kinematic transforms (no ROS).
"""
