"""SPH throughput benchmark (particles, neighbours, ms per step, interactions per second): the
same as `fsi bench sph`.

python benchmarks/sph_throughput.py --out runs/bench-sph [--quick]
"""

import sys

from fsi.studies.sph_bench import main

if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
