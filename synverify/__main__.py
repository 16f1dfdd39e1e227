"""``python -m synverify``: the ``synverify`` command."""

from .cli import run

if __name__ == "__main__":
    run()
