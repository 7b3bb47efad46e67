"""The operator's terminal UI (Textual): a thin shell over the same functions the CLI uses."""
