#!/usr/bin/env python
"""Play / export a trained policy (TorchScript).  Needs the learning stack (issue 4)."""
import sys

if __name__ == "__main__":
    sys.exit("play.py: no trained policy exists yet; the learning stack arrives with issue 4")
