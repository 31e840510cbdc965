"""Command-line tools without ros2cli: topic echo/pub, demands, bags."""
