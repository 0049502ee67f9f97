"""Success rate of the simulated folds with oracle perception and the oracle VLM.

Bar (issue 5): >= 90 % over 10 episodes each for fold_towel, fold_tshirt (short / long sleeves
alternate by episode) and fold_hoodie. The same as ``tracer-bt bench`` with two workers: a line
per episode, then the table; bench.json, bench.md and bench.png in the output folder.

    python benchmarks/bench_success.py                  # 3 tasks x 10 episodes, 2 processes
    python benchmarks/bench_success.py --episodes 2 --workers 1 fold_towel
"""

import argparse
import sys

from tracer_bt.bench.cli import add_arguments, main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser)
    parser.set_defaults(workers=2)
    sys.exit(main(parser.parse_args()))
