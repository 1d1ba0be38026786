import sys

try:  # Ctrl-C while the package imports: the CLI's one line, not a traceback
    from varistiff.cli import main
except KeyboardInterrupt:
    print("varistiff: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
