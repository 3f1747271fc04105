"""The `atepomdp` command: one click group, one module per subcommand (loaded lazily).

Exit status: 0 success, 1 runtime failure (an `AtepomdpError`), 2 usage error, 130 Ctrl-C,
128 + N ended by signal N (SIGTERM 143, SIGHUP 129).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import warnings

import click

from atepomdp import __version__
from atepomdp._lifetime import end_now, end_on_signals
from atepomdp.errors import AtepomdpError, Terminated

# subcommand name -> module under atepomdp.cli defining a click command named `command`
SUBCOMMANDS: dict[str, str] = {
    "layouts": "layouts",
    "show": "show",
    "build": "build",
    "inspect": "inspect",
    "solve": "solve",
    "trace": "trace",
    "simulate": "simulate",
    "reproduce": "reproduce",
    "studies": "studies",
    "random-layout": "random_layout",
    "evaluate": "evaluate",
    "plot": "plot",
    "convert": "convert",
    "play": "play",
    "replay": "replay",
    "learn": "learn",
}


class LazyGroup(click.Group):
    """A group whose subcommands are imported only when used, keeping start-up fast."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(
            name
            for name, module in SUBCOMMANDS.items()
            if importlib.util.find_spec(f"atepomdp.cli.{module}") is not None
        )

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        module = SUBCOMMANDS.get(cmd_name)
        if module is None or importlib.util.find_spec(f"atepomdp.cli.{module}") is None:
            return None
        command: click.Command = importlib.import_module(f"atepomdp.cli.{module}").command
        return command


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="atepomdp")
@click.option("-v", "--verbose", count=True, help="Say more about what is happening.")
@click.option("-q", "--quiet", is_flag=True, help="Print only results and errors.")
@click.pass_context
def cli(ctx: click.Context, verbose: int, quiet: bool) -> None:
    """Intention inference with ATE-POMDPs: layouts, models, pomdp-solve, simulations."""
    ctx.ensure_object(dict)
    ctx.obj["verbosity"] = -1 if quiet else verbose


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    """A Python warning as one line on stderr, like the command's errors."""
    click.echo(f"Warning: {message}", err=True)


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; user mistakes end with a message and exit 1, never a traceback.

    Ctrl-C exits 130 and SIGTERM / SIGHUP 128 + the signal (143 / 129), each after every
    cleanup has run: no child process, worker or temporary folder is left behind. Such an
    end is at once (`end_now`), so a program that calls this function does not get
    control back after an interruption.
    """
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        _run(argv)
    finally:  # an embedding program (or a test) gets its own warning display back
        warnings.showwarning = shown


def _run(argv: list[str] | None) -> None:
    """`main` without its warning display: the command, its errors and its exit."""
    end_on_signals()
    try:
        rc = cli.main(args=argv, prog_name="atepomdp", standalone_mode=False)
    except click.exceptions.Abort as exc:
        _interrupted(exc.__cause__ or exc.__context__)
        click.echo("Aborted.", err=True)
        sys.exit(1)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except AtepomdpError as exc:
        click.echo(f"Error: {exc}", err=True)
        sys.exit(1)
    except KeyboardInterrupt as exc:
        _interrupted(exc)
    except OSError as exc:
        click.echo(f"Error: {exc}", err=True)
        sys.exit(1)
    sys.exit(rc if isinstance(rc, int) else 0)


def _interrupted(cause: BaseException | None) -> None:
    """Exit for an interruption: `Terminated` 128 + its signal, Ctrl-C 130; else return.

    click turns a KeyboardInterrupt into `Abort`, keeping it as the cause.
    """
    if isinstance(cause, Terminated):
        click.echo("Terminated.", err=True)
        end_now(128 + cause.signum)
    if isinstance(cause, KeyboardInterrupt):
        click.echo("Interrupted.", err=True)
        end_now(130)
