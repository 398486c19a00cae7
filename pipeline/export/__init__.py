"""Exporters: views of the pipeline's clips for other tools (Foxglove MCAP)."""
