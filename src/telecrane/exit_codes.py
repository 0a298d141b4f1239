"""The exit statuses of every ``telecrane`` command (one place; ``docs/reliability.md``).

=====  ==============  ===========================================================
code   name            meaning
=====  ==============  ===========================================================
0      ``OK``          the command did what was asked
1      ``DIVERGED``    a simulation diverged (its files are written all the same),
                       or a batch command finished with failed runs
2      ``USAGE``       bad input or an operating-system error (file missing, folder
                       not writable, disk full, ...): one line on stderr, no traceback
3      ``INTERNAL``    a bug of telecrane: the traceback is printed, please report it
130    ``INTERRUPTED`` Ctrl-C (SIGINT): one line; finished results stay on disk
=====  ==============  ===========================================================
"""

from __future__ import annotations

__all__ = ["DIVERGED", "INTERNAL", "INTERRUPTED", "OK", "USAGE", "ignore_sigint"]

#: The command did what was asked.
OK = 0
#: A simulation diverged, or a batch finished with failed runs (results written all the same).
DIVERGED = 1
#: A user error (bad input) or an operating-system error, reported in one line.
USAGE = 2
#: An unexpected exception of telecrane itself (a bug); never shares 1 with "diverged".
INTERNAL = 3
#: Interrupted by Ctrl-C (128 + SIGINT, the shell convention).
INTERRUPTED = 130


def ignore_sigint() -> None:
    """Process-pool initializer: a worker ignores Ctrl-C and leaves it to its parent.

    A terminal's Ctrl-C reaches the whole process group; without this every worker would
    print its own KeyboardInterrupt traceback. The parent stops the workers and exits 130.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
