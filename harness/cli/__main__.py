"""`python -m harness.cli` runs the `pullup-jsb` command line."""

from harness.cli import app

app()
