"""`cmake --install` puts the package where Debian's python3 finds it: under the
prefix's lib/python3.X/dist-packages (on sys.path for the prefixes /usr/local and
/usr). Installed into a temporary prefix, it imports from there alone and runs.
"""
import os
import subprocess
import sys

BUILD = os.environ.get("WHIRL_BUILD_DIR", "")


def test_installed_module_imports_and_runs(tmp_path):
    assert BUILD, "WHIRL_BUILD_DIR is not set (run the tests through CTest)"
    prefix = tmp_path / "prefix"
    p = subprocess.run(["cmake", "--install", BUILD, "--prefix", str(prefix)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "dist-packages"
    assert (site / "whirl" / "__init__.py").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import whirl, sys; h = whirl.hopf(whirl.load_model('brake-sinou2004')); "
            "assert whirl.__file__.startswith(sys.argv[1]), whirl.__file__; print(h.frequency_hz)")
    p = subprocess.run([sys.executable, "-c", code, str(site)], capture_output=True, text=True, cwd=tmp_path, env=env,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert abs(float(p.stdout) - 170.99) < 0.01
