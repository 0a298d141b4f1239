"""``telecrane completion bash``: print a bash completion script for the command line.

Install it for the current shell with ``eval "$(telecrane completion bash)"``, or for good::

    telecrane completion bash > ~/.local/share/bash-completion/completions/telecrane

(zsh: ``autoload -U bashcompinit && bashcompinit`` first, then the same ``eval``.)

The script is generated from the argument parser itself, so it lists exactly the subcommands
and options of the installed version: option values from their ``choices``, folders after
``--out`` and other ``DIR`` options, nothing after numeric options, and for the positional
argument of ``simulate``, ``sweep``, ``tune`` and ``compare`` the names of the shipped
scenario or specification files beside the files of the current folder.
"""

from __future__ import annotations

import argparse
import shlex
import sys

#: Shipped TOML files offered for each command's positional argument (subfolder of
#: ``telecrane/scenarios``; "" is the scenarios themselves).
POSITIONAL_NAMES = {"simulate": "", "sweep": "sweeps", "tune": "tuning", "compare": "compare"}

SHELLS = ("bash",)


def option_words() -> dict[str, tuple[str, ...]]:
    """Values of options that the parser leaves free (checked in ``run``), by option string."""
    from telecrane.controllers import controller_names
    from telecrane.scenario import DISTURBANCES, MODES
    from telecrane.simulation import ENGINES

    return {
        "--controller": tuple(controller_names()),
        "--disturbance": DISTURBANCES,
        "--engine": ENGINES,
        "--mode": MODES,
    }


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "completion",
        help="print a shell completion script (bash)",
        description=(
            'Print a completion script: eval "$(telecrane completion bash)" enables it in the '
            "current shell; save it as ~/.local/share/bash-completion/completions/telecrane to "
            "keep it."
        ),
    )
    p.add_argument("shell", choices=SHELLS, help="the shell to complete for")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from telecrane.cli import build_parser

    sys.stdout.write(bash_script(build_parser(), option_words()))
    return 0


def _words(items) -> str:
    return shlex.quote(" ".join(str(i) for i in items))


def _value_case(action: argparse.Action, words: dict[str, tuple[str, ...]]) -> str | None:
    """The bash ``case`` branch completing the value of an option (None: takes no value)."""
    if action.nargs == 0 or not action.option_strings:
        return None
    pattern = "|".join(action.option_strings)
    choices = action.choices or next((words[s] for s in action.option_strings if s in words), None)
    if choices:
        body = f'COMPREPLY=($(compgen -W {_words(choices)} -- "$cur"))'
    elif action.metavar == "DIR" or action.dest in ("out", "out_dir"):
        body = 'COMPREPLY=($(compgen -d -- "$cur"))'
    elif action.type in (int, float):
        body = "COMPREPLY=()"
    else:
        body = 'COMPREPLY=($(compgen -f -- "$cur"))'
    return f"            {pattern}) {body}; return;;"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def bash_script(
    parser: argparse.ArgumentParser, words: dict[str, tuple[str, ...]] | None = None
) -> str:
    """A bash completion script (``complete -F _telecrane telecrane``) for ``parser``.

    ``words`` gives the values of options without ``choices`` (:func:`option_words`).
    """
    words = words or {}
    from telecrane.scenarios import shipped

    subs = _subparsers(parser)
    top = [*subs, *(s for a in parser._actions for s in a.option_strings)]
    branches = []
    for name, sub in subs.items():
        opts = [s for a in sub._actions for s in a.option_strings]
        values = [c for a in sub._actions if (c := _value_case(a, words))]
        positional = (
            f'COMPREPLY=($(compgen -W {_words(shipped(POSITIONAL_NAMES[name]))} -- "$cur") '
            '$(compgen -f -- "$cur"))'
            if name in POSITIONAL_NAMES
            else 'COMPREPLY=($(compgen -f -- "$cur"))'
        )
        if any(not a.option_strings and a.choices for a in sub._actions):
            choices = [
                c for a in sub._actions if not a.option_strings and a.choices for c in a.choices
            ]
            positional = f'COMPREPLY=($(compgen -W {_words(choices)} -- "$cur"))'
        case = "\n".join(values) if values else "            --) ;;"
        branches.append(
            f"    {name})\n"
            f'        case "$prev" in\n{case}\n        esac\n'
            f'        if [[ "$cur" == -* ]]; then\n'
            f'            COMPREPLY=($(compgen -W {_words(opts)} -- "$cur"))\n'
            f"        else\n            {positional}\n        fi\n        ;;"
        )
    return (
        "# bash completion for telecrane (generated by `telecrane completion bash`)\n"
        "_telecrane() {\n"
        '    local cur="${COMP_WORDS[COMP_CWORD]}" prev="${COMP_WORDS[COMP_CWORD-1]}" cmd="" i\n'
        "    for ((i = 1; i < COMP_CWORD; i++)); do\n"
        '        case "${COMP_WORDS[i]}" in -*) ;; *) cmd="${COMP_WORDS[i]}"; break;; esac\n'
        "    done\n"
        '    if [[ -z "$cmd" ]]; then\n'
        f'        COMPREPLY=($(compgen -W {_words(top)} -- "$cur"))\n'
        "        return\n"
        "    fi\n"
        '    case "$cmd" in\n' + "\n".join(branches) + "\n    esac\n"
        "}\n"
        "complete -o filenames -F _telecrane telecrane\n"
    )
