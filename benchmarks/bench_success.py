"""Success rate of the simulated folds with oracle perception and the oracle VLM.

Bar (issue 5): >= 90 % over 10 seeds each for fold_towel, fold_tshirt (short / long sleeves
alternate by seed) and fold_hoodie. Prints one line per run, then JSON and a table.

    python benchmarks/bench_success.py                 # 3 tasks x 10 seeds, 2 processes
    python benchmarks/bench_success.py --seeds 2 --jobs 1 fold_towel
"""

import argparse
import sys

from tracer_bt.bench.cli import add_arguments, main  # noqa: E402

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser)
    parser.set_defaults(jobs=2, json=None)
    sys.exit(main(parser.parse_args()))
