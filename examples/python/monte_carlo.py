"""Squeal propensity by Monte Carlo: the brake at its nominal 10 bar with an uncertain
friction coefficient mu (normal, mean 0.40, sd 0.03) and an uncertain linear contact
stiffness K1 (lognormal, median the model's, 15 % scatter). Each sample is linearised
at its equilibrium; the share of unstable samples estimates the probability of squeal,
with a 95 % Wilson score interval. Beside it, the share whose mu exceeds the Hopf value
mu0 of its own K1: the same verdict from the Hopf point alone.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/monte_carlo.py [samples]
"""
import math
import sys

import numpy as np

import whirl


def wilson(successes, n, z=1.959964):
    """The Wilson score interval of a binomial proportion (95 % for z = 1.96)."""
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


samples = int(sys.argv[1]) if len(sys.argv) > 1 else 400
rng = np.random.default_rng(2004)
brake = whirl.load_model("brake-sinou2004")
K1 = brake.parameters["K1"].value
mu = rng.normal(0.40, 0.03, samples)
k1 = K1 * rng.lognormal(0.0, 0.15, samples)
unstable = np.array([not whirl.eigen(brake.with_parameters(mu=m, K1=k)).stable for m, k in zip(mu, k1)])
above_hopf = np.array([m > whirl.hopf(brake.with_parameters(K1=k)).critical_value for m, k in zip(mu, k1)])
share = unstable.mean()
low, high = wilson(int(unstable.sum()), samples)
print(f"{samples} samples: squeal propensity {100 * share:.1f} % (95 % Wilson interval {100 * low:.1f} - "
      f"{100 * high:.1f} %)")
print(f"samples above their own Hopf point mu0(K1): {100 * above_hopf.mean():.1f} %, "
      f"agreeing with the eigenvalues on {100 * np.mean(above_hopf == unstable):.1f} % of them")
