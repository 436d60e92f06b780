import sys

try:
    from .cli.commands import main
except KeyboardInterrupt:  # the package's loading is covered by _interrupts.quiet_while_loading
    sys.stderr.write("simmodheli: interrupted while starting; wrote nothing\n")
    sys.exit(130)

sys.exit(main())
