"""python -m tcsim.stability ARGS: the same as ``tcsim stability ARGS``."""

import sys


def main(argv=None) -> int:
    """``tcsim stability`` with these arguments (default: the command line's)."""
    from tcsim.study.cli import main as cli
    return cli(["stability", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
