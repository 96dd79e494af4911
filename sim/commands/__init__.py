"""``ucql`` subcommands that need the simulator (registered in ucql.cli.COMMANDS)."""
