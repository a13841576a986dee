import os
import sys

try:
    from .tools.cli import main
except KeyboardInterrupt:  # Ctrl-C while the command's modules load
    print("soccer: interrupted", file=sys.stderr)
    sys.exit(130)

code = main()
# Done, every file finished: end now. In the interpreter's shutdown the signal handlers are back at their
# defaults while threads of rerun and pyarrow still run, so a second Ctrl-C there would kill the process
# and replace the command's exit status.
sys.stdout.flush()
sys.stderr.flush()
os._exit(code)
