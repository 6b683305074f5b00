#!/usr/bin/python3
"""The cost of the Python binding: one Hopf point of the bundled brake through
`whirl.hopf(model)` against the same library call timed in a C++ loop in the same
process, with the module's own copy of the library (whirl._whirl._hopf_seconds).
The two are interleaved call by call, so that both see the same machine load; the
overhead is the ratio of the total times and, less sensitive to load bursts, the
median of the per-pair ratios.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [pairs]

Measured on the 2-core build machine: see the README ("Python module").
"""
import statistics
import sys
import time

import whirl
from whirl._whirl import _hopf_seconds

pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 1000


def measure(name):
    """(Python times, C++ times) of `pairs` interleaved calls, in s."""
    model = whirl.load_model(name)
    for _ in range(20):  # warm-up: first allocations, page faults, caches
        whirl.hopf(model)
        _hopf_seconds(model, 1)
    python, cpp = [], []
    for k in range(pairs):
        first_python = k % 2 == 0  # alternate the order within the pair
        if not first_python:
            cpp.append(_hopf_seconds(model, 1))
        t0 = time.perf_counter()
        whirl.hopf(model)
        python.append(time.perf_counter() - t0)
        if first_python:
            cpp.append(_hopf_seconds(model, 1))
    return python, cpp


for name in ("brake-sinou2004", "two-dof-mode-coupling"):
    python, cpp = measure(name)
    total = sum(python) / sum(cpp) - 1
    median = statistics.median(p / c for p, c in zip(python, cpp)) - 1
    print(f"one Hopf point of {name}, {pairs} interleaved pairs: C++ {1e3 * statistics.median(cpp):.3f} ms, "
          f"from Python {1e3 * statistics.median(python):.3f} ms (medians); binding overhead "
          f"{100 * total:+.2f} % of the total time, {100 * median:+.2f} % median per pair, "
          f"{1e6 * (statistics.median(python) - statistics.median(cpp)):+.1f} us")
print("target: < 5 % on the brake (the two-DOF model, whose Hopf point costs ~0.1 ms, shows the fixed cost)")
result = whirl.hopf("brake-sinou2004")
t0 = time.perf_counter()
for _ in range(100):
    result.to_dict()
print(f"to_dict() of the brake's Hopf result (the --json object as Python objects), when asked for: "
      f"{1e6 * (time.perf_counter() - t0) / 100:.0f} us")
