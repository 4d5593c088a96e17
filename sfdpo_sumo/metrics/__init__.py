"""Metrics: per-episode summaries and per-vehicle records, and their CSV export."""
