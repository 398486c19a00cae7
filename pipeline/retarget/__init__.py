"""Retargeting human motion to a robot: shape adaptation (SINK), targets, PhySINK, baselines."""
