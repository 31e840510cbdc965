"""The loop offline: scenarios (controller core + plant in lockstep), the compiled loop,
sweeps, the replay-and-fit twin, run figures, the numba cache (no ROS).
"""
