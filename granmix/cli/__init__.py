"""The ``granmix`` command line: :func:`main` and one module per part's commands.

``main`` parses and dispatches; each of ``data``, ``dem``, ``fitting``, ``validation``, ``reports``
and ``pipeline`` registers its subcommands and imports its work only when a command runs, so that
``granmix --help`` stays fast. This package sits on top of every other part and nothing imports it.
"""

from granmix.cli.entry import build_parser, main

__all__ = ["build_parser", "main"]
