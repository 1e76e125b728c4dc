"""Command-line interface. Each subcommand lives in a module `cmd_<name>.py`
exposing `register(subparsers)`; `main` discovers them."""
