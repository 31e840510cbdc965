# Kinematic P and C for rig.yaml (tensegrity-kinematics transforms; do not edit).
# Workspace coordinates: x, z, ry of the top plate -- lateral x, z
# [m] and the twist about y as the arc at the plate radius 0.343929 m [m];
# P = the pose Jacobian with respect to the muscle displacements at 4 bar, C = P^+.
# Give after config/controller.yaml (a later --params-file overrides).
/**:
  ros__parameters:
    P: [-0.886348118, -0.886348118, 0.950158007, 0.950158007,
        -1.15490725, 1.15490725, -0.289330623, 0.289330623,
        -0.32169067, 0.32169067, -0.32167149, 0.32167149]
    C: [-0.262479618, -0.577661121, 0.519583045,
        -0.262479618, 0.577661121, -0.519583045,
        0.281376026, 0.577695565, -2.07399486,
        0.281376026, -0.577695565, 2.07399486]
