"""``landnav`` (the console script) and ``python -m landnav``: the process set up for a command
(landnav.startup: before numpy's import), then the command line. Importing ``landnav.cli`` as a
library changes nothing in the process."""


def main() -> None:
    from landnav.startup import prepare_process
    prepare_process()
    from landnav.cli import main as cli_main
    cli_main()


if __name__ == "__main__":
    main()
