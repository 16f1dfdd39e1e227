"""``python -m synverify.cli``: the ``synverify`` command."""

from . import run

if __name__ == "__main__":
    run()
