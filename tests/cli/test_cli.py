#!/usr/bin/python3
"""End-to-end checks of the `whirl` command line.

usage: test_cli.py CHECK WHIRL_BINARY SOURCE_DIR

  errors          bad input gives one clear line and a distinct non-zero exit code,
                  never a crash or a NaN; --json output has the documented keys
  hopf_reference  `whirl hopf --json` at 10, 15, 20 bar against the independent
                  numpy/scipy transcription of docs/model.md (scripts/reference/), and
                  the two-DOF model against its closed form
  simulate_vs_hb  the settled time integration (every method) against the
                  full-system harmonic balance: two independent routes to one cycle
  trust           input errors are exit 2 before any solver (misspelt keys, inf stiffness,
                  derived -p, tension, caps), environment errors 5 (unwritable --out,
                  /dev/full, missing plotting script), meaningless results 4; outputs
                  whole or not at all; failed study/map points empty with a status
  json            every command's --json stdout is exactly one JSON object with the
                  provenance (version from CMakeLists.txt, model name, FNV-1a 64 of
                  the model file computed here, the --set values); whirl --version;
                  the report's plotting line on stderr only, silenced by -q
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

CHECK, WHIRL, SOURCE = sys.argv[1], sys.argv[2], sys.argv[3]
REFERENCE = os.path.join(SOURCE, "scripts", "reference", "brake_reference.py")
failures = []
passed = 0


def run(*args, expect=0):
    p = subprocess.run([WHIRL, *args], capture_output=True, text=True, timeout=600)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"whirl {' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def check(name, ok, detail=""):
    global passed
    if ok:
        passed += 1
        print(f"ok    {name}")
    else:
        failures.append(name)
        print(f"FAIL  {name}: {detail}")


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def errors():
    # Each bad input: the expected exit code and a word the one-line message must contain.
    bad_toml = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    bad_toml.write("dofs = [ { name = \"x\", inertia = 1.0 }\n[parameters\n")
    bad_toml.close()
    unknown_dof = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    unknown_dof.write('dofs = [ { name = "x", inertia = 1.0 } ]\n[parameters]\nk = { value = 1.0 }\n'
                      '[[spring]]\ndofs = ["y"]\nstiffness = "k"\n')
    unknown_dof.close()
    cases = [
        (["hopf", "--set", "foo=1"], 2, "foo"),
        (["hopf", "--set", "mu"], 2, "name=value"),
        (["hopf", "--set", "P=abc"], 2, "not a number"),
        (["hopf", "--model", "no-such-model"], 2, "no-such-model"),
        (["hopf", "--model", bad_toml.name], 2, bad_toml.name + ":"),
        (["equilibrium", "--model", unknown_dof.name], 2, "unknown DOF 'y'"),
        (["eigen", "--set", "ms=-5"], 2, "must be positive"),
        (["hopf", "--from", "0.01", "--to", "0.2"], 3, "no crossing"),
        (["hopf", "--parameter", "nope"], 2, "nope"),
        (["hopf", "--set", "F_hyd=3"], 2, "derived"),
        (["simulate", "--method", "euler"], 2, "euler"),
        (["limit-cycle", "--pade", "3-2"], 2, "--pade"),
        (["limit-cycle", "--method", "magic"], 2, "magic"),
        (["sweep", "--from", "0.3", "--to", "0.3"], 2, "range"),
        (["map", "--x", "mu", "--y", "mu"], 2, "differ"),
        (["simulate", "--dofs", "xs,qq", "--out", "/dev/null", "--t-end", "0.01"], 2, "qq"),
    ]
    for args, code, word in cases:
        p = subprocess.run([WHIRL, *args], capture_output=True, text=True, timeout=120)
        lines = [l for l in p.stderr.strip().splitlines() if l.strip() and "%" not in l]
        check(f"{' '.join(args)} -> exit {code}", p.returncode == code and len(lines) == 1 and word in lines[0],
              f"exit {p.returncode}, stderr {p.stderr!r}")
    os.unlink(bad_toml.name)
    os.unlink(unknown_dof.name)

    # --json: one object with the documented keys, and no NaN anywhere.
    h = run("hopf", "--json")
    j = json.loads(h.stdout)
    for key in ["status", "parameter", "critical_value", "frequency_hz", "omega_rad_s", "transversality", "equilibrium"]:
        check(f"hopf --json has '{key}'", key in j)
    check("hopf equilibrium is by DOF name", set(j["equilibrium"]) >= {"xs", "xr", "phis", "psa"})
    check("hopf --json has no NaN", "NaN" not in h.stdout and "nan" not in h.stdout.lower())
    for cmd in (["eigen", "--json"], ["equilibrium", "--json"], ["sweep", "--json", "--steps", "5", "--quiet"]):
        out = run(*cmd).stdout
        json.loads(out)
        check(f"{' '.join(cmd)} parses, no NaN", "NaN" not in out)
    # A Hopf point in another parameter than mu: P at fixed mu (the crossing exists near 10-20 bar for mu = 0.4).
    hp = json.loads(run("hopf", "--json", "--parameter", "P", "--from", "2e5", "--to", "3e6", "--set", "mu=0.40").stdout)
    check("hopf in P converges", hp["status"] == "converged", hp.get("message"))
    if hp["status"] == "converged":
        back = json.loads(run("hopf", "--json", "--set", f"P={hp['critical_value']}", "--from", "0.3",
                              "--to", "0.5").stdout)
        check("hopf in P is consistent with hopf in mu", rel(back["critical_value"], 0.40) < 1e-8,
              f"{back['critical_value']}")
    # The sweep writes continuous branches: the frequency of every branch moves by less than
    # a tenth of the smallest gap between branches from one step to the next.
    with tempfile.TemporaryDirectory() as d:
        csv = os.path.join(d, "sweep.csv")
        run("sweep", "--from", "0.3", "--to", "0.5", "--steps", "41", "--out", csv, "--quiet")
        rows = [l.split(",") for l in open(csv).read().strip().splitlines()[1:]]
        branches = {}
        for r in rows:
            branches.setdefault(int(r[1]), []).append((float(r[0]), float(r[2]), float(r[3])))
        jumps = max(max(abs(b[k + 1][2] - b[k][2]) for k in range(len(b) - 1)) for b in branches.values())
        check("sweep branches are continuous", jumps < 60.0, f"largest step in Im(lambda) {jumps} rad/s")
        crossing = [n for n, b in branches.items() if b[0][1] < 0 < b[-1][1]]
        check("exactly one branch crosses the axis in [0.3, 0.5]", len(crossing) == 1, f"{crossing}")


def hopf_reference():
    for P in (1e6, 1.5e6, 2e6):
        w = json.loads(run("hopf", "--json", "--set", f"P={P}").stdout)
        r = json.loads(subprocess.run(["/usr/bin/python3", REFERENCE, "hopf", "--P", str(P), "--json"],
                                      capture_output=True, text=True, timeout=600, check=True).stdout)
        check(f"P={P:g}: mu0 agrees with the reference to 1e-6",
              rel(w["critical_value"], r["critical_value"]) < 1e-6, f"{w['critical_value']} vs {r['critical_value']}")
        check(f"P={P:g}: frequency agrees to 1e-5", rel(w["frequency_hz"], r["frequency_hz"]) < 1e-5,
              f"{w['frequency_hz']} vs {r['frequency_hz']}")
        check(f"P={P:g}: transversality agrees to 1e-4", rel(w["transversality"], r["dsigma_dp"]) < 1e-4,
              f"{w['transversality']} vs {r['dsigma_dp']}")
        worst = max(abs(w["equilibrium"][k] - r["equilibrium"][k]) / max(abs(r["equilibrium"][k]), 1e-12)
                    for k in r["equilibrium"])
        check(f"P={P:g}: equilibrium agrees to 1e-6", worst < 1e-6, f"worst relative difference {worst}")
    # Two-DOF model: the closed form of docs/model.md.
    for c, kc in ((0.05, 0.3), (0.1, 0.5), (0.02, 0.25)):
        k1, k2 = 1.0, 1.5
        mu0 = (((k1 - k2) / 2) ** 2 + c * c * (k1 + k2) / 2) / kc ** 2
        w0 = math.sqrt((k1 + k2) / 2)
        j = json.loads(run("hopf", "--json", "--model", "two-dof-mode-coupling", "--set", f"c={c}", "--set",
                           f"kc={kc}", "--from", "0.05", "--to", str(3 * mu0)).stdout)
        check(f"two-DOF c={c} kc={kc}: mu0 to 1e-10", rel(j["critical_value"], mu0) < 1e-10,
              f"{j['critical_value']} vs {mu0}")
        check(f"two-DOF c={c} kc={kc}: omega0 to 1e-10", rel(j["omega_rad_s"], w0) < 1e-10,
              f"{j['omega_rad_s']} vs {w0}")


def simulate_vs_hb():
    hb = json.loads(run("limit-cycle", "--json").stdout)
    check("hb converged", hb["status"] == "converged", hb.get("message"))
    main_dofs = ["xs", "xr", "ths", "thr", "pss", "psr", "phis"]
    for method in ("adaptive", "implicit", "rk4"):
        s = json.loads(run("simulate", "--mu-factor", "1.1", "--method", method, "--json", "--quiet").stdout)
        check(f"{method}: settled", s["settled"], s.get("message"))
        worst = max(rel(s["half_peak_to_peak"][d], hb["half_peak_to_peak"][d]) for d in main_dofs)
        check(f"{method}: amplitudes agree with full HB to 0.5 %", worst < 5e-3, f"worst {worst:.2e}")
        check(f"{method}: frequency agrees with full HB to 0.1 %", rel(s["frequency_hz"], hb["frequency_hz"]) < 1e-3,
              f"{s['frequency_hz']} vs {hb['frequency_hz']}")
        check(f"{method}: discs stay in contact", not s["contact"]["lost"])
    # The sparse path (IDA + KLU, docs/fe-models.md): the recorded DOFs only, the same cycle.
    s = json.loads(run("simulate", "--mu-factor", "1.1", "--linear-solver", "sparse", "--dofs",
                       ",".join(main_dofs), "--json", "--quiet").stdout)
    check("sparse: settled", s["settled"], s.get("message"))
    check("sparse: JSON has dofs and linear_solver", s.get("dofs") == 15 and s.get("linear_solver") == "sparse",
          f"{s.get('dofs')} {s.get('linear_solver')}")
    check("sparse: reports the recorded DOFs", sorted(s["half_peak_to_peak"]) == sorted(main_dofs),
          str(list(s["half_peak_to_peak"])))
    worst = max(rel(s["half_peak_to_peak"][d], hb["half_peak_to_peak"][d]) for d in main_dofs)
    check("sparse: amplitudes agree with full HB to 0.5 %", worst < 5e-3, f"worst {worst:.2e}")
    check("sparse: discs stay in contact", not s["contact"]["lost"])


def trust():
    brake = open(os.path.join(SOURCE, "models", "brake-sinou2004.toml")).read()
    with tempfile.TemporaryDirectory() as d:
        misspelt = os.path.join(d, "frition.toml")
        at = brake.index("friction", brake.index("[[contact]]"))
        open(misspelt, "w").write(brake[:at] + "frition" + brake[at + len("friction"):])
        line = brake[:at].count("\n") + 1
        existing = os.path.join(d, "a-file")
        open(existing, "w").write("keep")
        # (arguments, exit code, a word of the one-line message); every one of these ran a solver
        # (or hung, or crashed) before: exit 3 or 4 for invalid input, 0 with a silent wrong answer.
        cases = [
            (["eigen", "--model", misspelt, "--set", "mu=0.45"], 2, f"{misspelt}:{line}: unknown key 'frition' in [[contact]]: did you mean 'friction'?"),
            (["hopf", "-p", "F_hyd"], 2, "derived"),
            (["sweep", "-p", "F_hyd", "--steps", "3"], 2, "derived"),
            (["hopf", "--set", "K_pss=1e308"], 2, "overflows"),
            (["eigen", "--set", "I_phis=1e-320"], 2, "overflows"),
            (["sweep", "--set", "K_pss=1e308", "--steps", "3"], 2, "overflows"),
            (["eigen", "--set", "P=-1e6"], 2, "tension"),
            (["map", "--threads", "100000"], 2, "threads"),
            (["map", "--x-steps", "100000", "--y-steps", "100000"], 2, "grid points"),
            (["limit-cycle", "--harmonics", "100000"], 2, "harmonics"),
            (["limit-cycle", "--method", "reduced", "--order", "50"], 2, "order"),
            (["limit-cycle", "--method", "reduced", "--pade", "3/2x"], 2, "--pade"),
            (["simulate", "--step", "-1e-4"], 2, "step"),
            (["sweep", "--steps", "3", "--out", "/dev/full"], 5, "disk full"),
            (["sweep", "--steps", "3", "--out", os.path.join(d, "no", "such", "x.csv")], 5, "no folder"),
            (["report", "--fast", "--out", existing], 5, "not a folder"),
            (["report", "--fast", "--out", os.path.join(d, "r"), "--script", "/nonexistent/make_report.py"], 5,
             "no plotting script"),
            (["limit-cycle", "--method", "reduced", "--order", "12"], 4, "validity"),
            # c = 1e-9: the critical pair 1e-9 from its partner, its transversality 80,000 times too
            # small (docs/method.md section 4); exit 0 before.
            (["hopf", "--model", "two-dof-mode-coupling", "--set", "c=1e-9"], 4, "nearly defective"),
            (["simulate"], 3, "decays to the equilibrium"),  # mu = 0.3 < mu0: measured a 6 kHz "cycle", exit 4
            (["branch", "--set", "P=2e6", "--no-checks", "--time-limit", "0.3", "--out", os.path.join(d, "b.csv")], 7,
             "time limit"),
            (["branch", "--time-limit", "-1"], 2, "time-limit"),
        ]
        for args, code, word in cases:
            p = subprocess.run([WHIRL, *args, "-q"], capture_output=True, text=True, timeout=600)
            lines = [l for l in p.stderr.strip().splitlines() if l.strip() and "warning" not in l]
            check(f"{' '.join(args)} -> exit {code}", p.returncode == code and len(lines) == 1 and word in lines[0],
                  f"exit {p.returncode}, stderr {p.stderr[-400:]!r}")
        check("an unwritable --out is found before the computation (no file left behind)",
              sorted(os.listdir(d)) == ["a-file", "frition.toml"], f"{os.listdir(d)}")
        # A nearly coalescing pair that is still resolved: converged, with the ratio and a warning.
        h = json.loads(run("hopf", "--model", "two-dof-mode-coupling", "--set", "c=1e-6", "--json").stdout)
        check("hopf: a nearly coalescing pair is converged with its coalescence ratio in the JSON",
              h["status"] == "converged" and 1e-5 < h["coalescence"] < 1e-3 and h["eigenvalue_condition"] > 1e5, f"{h}")
        p = run("hopf", "--model", "two-dof-mode-coupling", "--set", "c=1e-6")
        check("hopf: ... and a warning in the report", "warning: two modes nearly coalesce" in p.stdout, p.stdout)
        p = run("simulate", "-p", "P", "--mu-factor", "1.1", "-q", expect=3)
        check("simulate without a Hopf point prints no numbers for the run that did not happen",
              "P = 0" not in p.stdout and "nan" not in p.stdout, p.stdout)
        p = subprocess.run([WHIRL, "eigen", "--json"], stdout=open("/dev/full", "w"), stderr=subprocess.PIPE, text=True)
        check("--json onto a full disk -> exit 5", p.returncode == 5, p.stderr)
        # A huge perturbation on the adaptive and implicit methods ends (the step size collapses).
        for method in ("adaptive", "implicit"):
            p = run("simulate", "--perturbation", "1e6", "--method", method, "-q", expect=None)
            check(f"simulate --perturbation 1e6 --method {method} ends with a status", p.returncode in (3, 4),
                  f"exit {p.returncode}: {p.stderr[-300:]}")
        # Failed study points: empty fields and a status column, never zeros (kc = 0.01 puts the
        # two-DOF Hopf point at mu0 = 656, outside the search range).
        csv = os.path.join(d, "study.csv")
        p = run("study", "--model", "two-dof-mode-coupling", "-p", "kc", "--values", "0.3,0.01", "--no-reduced",
                "--out", csv, "-q", expect=None)
        rows = [l.split(",") for l in open(csv).read().strip().splitlines()]
        header, good, bad = rows[0], rows[1], rows[2]
        check("study CSV has a status column", header[-1] == "status" and good[-1] == "converged", f"{header} {good}")
        check("study CSV: the failed point has empty fields and says why",
              bad[-1].startswith("hopf ") and all(v == "" for v in bad[1:-1]), f"{bad}")
        check("study with a failed point exits non-zero", p.returncode != 0, f"{p.returncode}")
        # map: every grid row carries its status ("no-equilibrium" rows have empty fields)
        grid = os.path.join(d, "map.csv")
        p = run("map", "--model", "two-dof-mode-coupling", "--x", "mu", "--y", "kc", "--x-steps", "3", "--y-steps", "3",
                "--y-from", "0.2", "--y-to", "0.4", "--no-boundary", "--out", grid, "-q")
        rows = [l.split(",") for l in open(grid).read().strip().splitlines()]
        check("map CSV has a status column", rows[0][-1] == "status" and all(r[-1] == "converged" for r in rows[1:]),
              f"{rows[:2]}")
        # whirl models: the bundled models and one model's parameters with units
        listing = run("models").stdout
        check("whirl models lists the bundled models", "brake-sinou2004" in listing and "two-dof-mode-coupling" in listing,
              listing)
        shown = run("models", "brake-sinou2004").stdout
        check("whirl models NAME shows parameters with units and descriptions",
              re.search(r"K_rod\s+1e\+08 N/m\s+axial stiffness of the brake rod", shown) is not None, shown[:500])


def fnv1a_64(data):
    """FNV-1a 64 (offset basis 0xcbf29ce484222325, prime 0x100000001b3), written from its definition."""
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def one_object(name, p):
    """stdout parses as exactly one JSON object (json.loads rejects text before or after it)."""
    try:
        j = json.loads(p.stdout)
    except json.JSONDecodeError as e:
        check(f"{name}: stdout is one JSON object", False, f"{e}: {p.stdout[:200]!r}")
        return None
    check(f"{name}: stdout is one JSON object", isinstance(j, dict), type(j).__name__)
    return j if isinstance(j, dict) else None


def provenance_of(model_file, overrides):
    version = re.search(r"project\(whirl VERSION ([0-9.]+)", open(os.path.join(SOURCE, "CMakeLists.txt")).read())[1]
    name = os.path.splitext(os.path.basename(model_file))[0]
    digest = fnv1a_64(open(model_file, "rb").read())
    return {"version": version, "model": name, "model_hash": f"fnv1a64:{digest:016x}", "overrides": overrides}


def json_output():
    version = provenance_of(os.path.join(SOURCE, "models", "two-dof-mode-coupling.toml"), {})["version"]
    v = run("--version")
    check("whirl --version prints the CMake project version", v.stdout.strip() == f"whirl {version}", v.stdout)

    # Every command on the two-DOF model (seconds), with an override; the brake's hopf for its own hash.
    two_dof = os.path.join(SOURCE, "models", "two-dof-mode-coupling.toml")
    common = ["--model", two_dof, "--set", "k3=0.6", "--set", "c=0.04", "--json", "--quiet"]
    expected = provenance_of(two_dof, {"c": 0.04, "k3": 0.6})
    with tempfile.TemporaryDirectory() as d:
        commands = [
            ["equilibrium"], ["eigen"], ["sweep", "--steps", "5"], ["hopf"],
            ["map", "--x", "mu", "--y", "kc", "--x-steps", "5", "--y-steps", "5", "--y-from", "0.2", "--y-to", "0.4"],
            ["simulate", "--mu-factor", "1.1", "--t-end", "1500"], ["limit-cycle"], ["limit-cycle", "--method", "reduced", "--pade", "none"],
            ["branch", "--to-factor", "1.05", "--no-checks"], ["study", "--parameter", "kc", "--values", "0.3", "--no-reduced"],
            ["report", "--fast", "--no-branch", "--out", os.path.join(d, "report")],
        ]
        # The exit code is not this check's business: a command that fails prints its JSON all the same
        # (the two-DOF report ends 'singular': its series has no Pade approximant).
        for cmd in commands:
            p = run(*cmd, *common, expect=None)
            j = one_object(cmd[0], p)
            if j is not None:
                check(f"{' '.join(cmd)}: provenance", j.get("whirl") == expected, f"{j.get('whirl')} vs {expected}")
        check("report -q: no plotting line", "make_report.py:" not in p.stderr, p.stderr[-300:])  # the last command
        summary = json.load(open(os.path.join(d, "report", "summary.json")))
        check("report summary.json: provenance", summary.get("whirl") == expected, f"{summary.get('whirl')}")
        # Without -q the plotting script's closing line goes to stderr, never to stdout.
        loud = run("report", "--fast", "--no-branch", "--json", "--model", two_dof, "--out", os.path.join(d, "loud"),
                   expect=None)
        one_object("report (not quiet)", loud)
        check("report: the plotting line is on stderr", "make_report.py:" in loud.stderr, loud.stderr[-300:])
    brake = os.path.join(SOURCE, "models", "brake-sinou2004.toml")
    j = one_object("hopf (brake)", run("hopf", "--json", "--set", "P=1.5e6"))
    if j is not None:
        check("hopf (brake): provenance", j.get("whirl") == provenance_of(brake, {"P": 1.5e6}), f"{j.get('whirl')}")


{"errors": errors, "hopf_reference": hopf_reference, "simulate_vs_hb": simulate_vs_hb, "json": json_output,
 "trust": trust}[CHECK]()
print(f"{passed} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
