"""Subcommands of the ``motive`` command: one module each, with ``register(subparsers, common)``.

``common`` is a parent parser carrying ``--json`` and ``--debug``; pass it as
``parents=[common]`` to every parser you add.
"""
