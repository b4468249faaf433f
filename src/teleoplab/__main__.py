"""``python -m teleoplab`` runs the command line."""

from teleoplab.cli import main

if __name__ == "__main__":  # not when a worker process (spawn) imports this module again
    main()
