"""One module per ``ucql`` subcommand: ``add_arguments(parser)`` and ``run(args) -> int``."""
