"""The long fuzz: every Hypothesis property of the tests, random and with many examples.

Run: ``.venv/bin/python benchmarks/fuzz.py [--examples 2000] [--seed N]`` from the repository root.

The test run itself is derandomized (tests/conftest.py's ``ci`` profile: the same examples every
time, so that it never fails at random, 60 per fuzz test). This script runs the same tests under
the ``fuzz`` profile: a random seed (printed, or ``--seed``, so that a failure can be rerun with
the same seed), ``GAITDATA_FUZZ_EXAMPLES`` examples per fuzz test of tests/test_robustness.py (and
per property without its own count), serially, and prints the outcome counts per test (answered,
refused with exit 1 or 2: ``GAITDATA_FUZZ_REPORT``) and the wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Test files with Hypothesis properties.
PROPERTY_TESTS = (
    "tests/test_robustness.py",
    "tests/runtime/trajectory/test_profiles.py",
    "tests/runtime/trajectory/test_evaluate.py",
    "tests/runtime/trajectory/test_hermite.py",
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=2000, help="examples per fuzz test (default 2000)")
    parser.add_argument("--seed", type=int, default=None, help="Hypothesis seed (default: a random one, printed)")
    args = parser.parse_args(argv)
    seed = args.seed if args.seed is not None else random.SystemRandom().randrange(2**32)
    with tempfile.TemporaryDirectory(prefix="gaitdata-fuzz-") as scratch:
        report = Path(scratch) / "outcomes.json"
        env = dict(os.environ, GAITDATA_FUZZ_EXAMPLES=str(args.examples), GAITDATA_HYPOTHESIS_PROFILE="fuzz",
                   GAITDATA_FUZZ_REPORT=str(report))
        print(f"fuzz: {args.examples} examples per fuzz test, seed {seed} (rerun: --seed {seed})", flush=True)
        start = time.perf_counter()
        # serially (-n 0): the outcome counts are kept per process
        result = subprocess.run([sys.executable, "-m", "pytest", "-n", "0", "-q", "-p", "no:cacheprovider",
                                 f"--hypothesis-seed={seed}", *PROPERTY_TESTS], cwd=ROOT, env=env)
        wall = time.perf_counter() - start
        counts = json.loads(report.read_text()) if report.is_file() else {}
    for test, outcomes in counts.items():
        print(f"  {test:<45} " + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items())))
    print(f"fuzz: exit {result.returncode} after {wall:.0f} s")
    return result.returncode


if __name__ == "__main__":
    sys.exit(main())
