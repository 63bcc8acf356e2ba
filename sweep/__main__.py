import sys

try:
    from sweep.cli import main
except KeyboardInterrupt:  # Ctrl-C while it starts: a message, not the imports' traceback
    sys.stderr.write("interrupted while starting: nothing was done\n")
    raise SystemExit(130) from None

raise SystemExit(main())
