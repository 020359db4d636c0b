"""One module per ``sdc`` subcommand; each defines ``register(subparsers)``."""
