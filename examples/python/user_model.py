"""A user model built from a Python dict with the structure of a model file: the
two-DOF mode-coupling oscillator, generated in a loop over the coupling stiffness kc,
its Hopf point checked against the closed form
    mu0 = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2,   omega0 = sqrt((k1 + k2)/2).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/user_model.py
"""
import math

import whirl


def two_dof(kc, k1=1.0, k2=1.5, c=0.05, k3=0.5):
    number = lambda v, unit, text: {"value": v, "unit": unit, "description": text}  # noqa: E731
    return {
        "model": {"name": f"two-dof-kc{kc:g}", "description": "two-DOF flutter oscillator with cubic springs"},
        "dofs": [{"name": f"x{i}", "inertia": "m", "unit": "m", "description": f"mass {i}"} for i in (1, 2)],
        "parameters": {"mu": number(0.5, "-", "friction coefficient"), "m": number(1.0, "kg", "masses"),
                       "k1": number(k1, "N/m", "stiffness 1"), "k2": number(k2, "N/m", "stiffness 2"),
                       "kc": number(kc, "N/m", "coupling"), "c": number(c, "N s/m", "damping"),
                       "k3": number(k3, "N/m^3", "cubic springs")},
        "block": [{"dofs": ["x1", "x2"], "stiffness": [["k1", "-mu * kc"], ["kc", "k2"]],
                   "damping": [["c", 0.0], [0.0, "c"]]}],
        "polynomial_spring": [{"dofs": [f"x{i}"], "law": [0.0, 0.0, "k3"]} for i in (1, 2)],
    }


print(f"{'kc (N/m)':>9} {'mu0 whirl':>14} {'mu0 exact':>14} {'f0 (Hz)':>9} {'x1 at 1.2 mu0 (m)':>18}")
for kc in (0.3, 0.4, 0.5, 0.6):
    model = whirl.model_from_dict(two_dof(kc))
    h = whirl.hopf(model)
    exact = (((1.0 - 1.5) / 2) ** 2 + 0.05 ** 2 * (1.0 + 1.5) / 2) / kc ** 2
    assert abs(h.critical_value - exact) < 1e-9 * exact, (h.critical_value, exact)
    assert abs(h.omega_rad_s - math.sqrt(1.25)) < 1e-9
    cycle = whirl.limit_cycle(model, mu_factor=1.2)
    print(f"{kc:9.2f} {h.critical_value:14.10f} {exact:14.10f} {h.frequency_hz:9.5f} {cycle.half_peak_to_peak[0]:18.6e}")
