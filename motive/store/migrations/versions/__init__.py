"""Revisions of the library schema (one module per schema version)."""
