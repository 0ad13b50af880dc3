"""The ``gimbal-cosim`` command: each module contributes its own subcommand."""
import argparse
import sys

from gimbal_common.errors import GimbalCosimError


def make_parser():
    parser = argparse.ArgumentParser(prog="gimbal-cosim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    from gimbal_design import cli as design_cli

    from . import build, commands, ssp, sweep, thesis
    build.add_parser(sub)
    commands.add_parsers(sub)
    design_cli.add_parser(sub)
    thesis.add_parser(sub)
    ssp.add_parser(sub)
    sweep.add_parser(sub)
    return parser


def main(argv=None):
    args = make_parser().parse_args(argv)
    try:
        return args.func(args) or 0
    except GimbalCosimError as exc:
        print(f"gimbal-cosim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
