"""The package version, in a module of its own so that any layer can read it without importing
the package (whose ``__init__`` imports the layers)."""

__version__ = "0.3.0"
