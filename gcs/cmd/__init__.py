"""Handlers of the ``vantage`` subcommands; each is a thin shell over library functions."""
