"""The paper's pipeline on the bundled brake (Sinou, Thouverez & Jezequel 2004), from Python:
equilibrium -> complex eigenvalues -> Hopf point -> limit cycle by the paper's reduced chain,
by the full-system harmonic balance and by time integration, at mu = 1.1 mu0.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/paper_pipeline.py
"""
import whirl

brake = whirl.load_model("brake-sinou2004")
eq = whirl.equilibrium(brake)
modes = whirl.eigen(brake.with_parameters(mu=0.45))
hopf = whirl.hopf(brake)
print(f"equilibrium: xs = {eq.q[0]:.4e} m; at mu = 0.45: {modes.unstable_modes} unstable mode(s)")
print(f"Hopf point: mu0 = {hopf.critical_value:.8f}, {hopf.frequency_hz:.2f} Hz, {hopf.direction}")
routes = {
    "reduced chain (m=2, Pade [3/2], H=1)": whirl.limit_cycle(brake, mu_factor=1.1, method="reduced"),
    "full-system HB (H=7)": whirl.limit_cycle(brake, mu_factor=1.1),
    "time integration (adaptive)": whirl.simulate(brake, mu_factor=1.1),
}
xs, phis = brake.dof_names.index("xs"), brake.dof_names.index("phis")
print(f"{'route at 1.1 mu0':38} {'xs (m)':>11} {'phis (rad)':>11} {'f (Hz)':>9}")
for name, cycle in routes.items():
    a = cycle.half_peak_to_peak
    print(f"{name:38} {a[xs]:11.4e} {a[phis]:11.4e} {cycle.frequency_hz:9.3f}")
