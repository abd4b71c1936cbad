"""Gain-table writers: robust-pi/gains@1 JSON and its CSV twin (docs/formats.md §gains)."""
