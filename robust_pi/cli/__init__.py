"""The ``robust-pi`` command line: a thin typed adapter over library calls (docs/cli.md)."""
