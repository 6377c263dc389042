"""The ``python -m experiments`` commands: one module per command, named as the command, each with ``main(argv)``."""
