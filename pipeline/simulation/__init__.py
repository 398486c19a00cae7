"""Simulating the robot in MuJoCo: the scene, and backends that step many copies of it (CPU, Warp)."""
