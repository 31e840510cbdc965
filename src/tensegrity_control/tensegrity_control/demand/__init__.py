"""What the controller is asked to do: waveforms, demand signals, pose demands (no ROS)."""
