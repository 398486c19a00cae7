"""Robots: one YAML file in ``conf/robot/`` per robot, a Pinocchio model built from its MJCF."""
