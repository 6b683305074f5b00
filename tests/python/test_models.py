"""Models: a model built from a Python dict equals the same model read from its
TOML file (every parameter, DOF, matrix, the non-linear forces and the results);
parameters with units and descriptions; with_parameters() against --set.
"""
import os
import tomllib

import numpy as np
import pytest

import whirl
from conftest import SOURCE, cli_json, first_difference

BUNDLED = ["brake-sinou2004", "two-dof-mode-coupling"]


def model_file(name):
    return os.path.join(SOURCE, "models", name + ".toml")


def assert_same_model(a, b):
    assert (a.name, a.description) == (b.name, b.description)
    assert [(d.name, d.unit, d.description) for d in a.dofs] == [(d.name, d.unit, d.description) for d in b.dofs]
    pa, pb = a.parameters, b.parameters
    assert list(pa) == list(pb)
    for name in pa:
        x, y = pa[name], pb[name]
        assert (x.value, x.unit, x.description, x.derived, x.expression) == \
               (y.value, y.unit, y.description, y.derived, y.expression), name
    sa, sb = a.assemble(), b.assemble()
    for field in ("mass", "damping", "stiffness", "load"):
        assert np.array_equal(getattr(sa, field), getattr(sb, field)), field
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.normal(scale=1e-5, size=sa.size)
        assert np.array_equal(sa.nonlinear_force(q), sb.nonlinear_force(q))
        assert np.array_equal(sa.nonlinear_jacobian(q), sb.nonlinear_jacobian(q))


@pytest.mark.parametrize("name", BUNDLED)
def test_dict_model_equals_the_toml_model(name):
    with open(model_file(name), "rb") as f:
        definition = tomllib.load(f)
    from_dict = whirl.model_from_dict(definition)
    from_file = whirl.load_model(name)
    assert_same_model(from_dict, from_file)
    # The same numbers come out of the whole pipeline; only the hash of the text differs.
    a, b = whirl.hopf(from_dict).to_dict(), whirl.hopf(from_file).to_dict()
    assert a["whirl"].pop("model_hash") != b["whirl"].pop("model_hash")
    assert first_difference(a, b) is None
    # And the generated TOML text reads back to the same dict.
    assert tomllib.loads(whirl.model_to_toml(definition)) == definition


def test_readme_example_as_a_dict():
    definition = {
        "dofs": [{"name": "x1", "inertia": "m", "unit": "m", "description": "mass 1"},
                 {"name": "x2", "inertia": "m", "unit": "m", "description": "mass 2"}],
        "parameters": {"mu": {"value": 0.5, "unit": "-", "description": "friction coefficient"},
                       "m": {"value": 1.0, "unit": "kg", "description": "masses"}},
        "derived": {"kc": {"expression": "0.3 * sqrt(m)", "unit": "N/m", "description": "coupling"}},
        "block": [{"dofs": ["x1", "x2"], "stiffness": [[1.0, "-mu * kc"], ["kc", 1.5]],
                   "damping": [[0.05, 0.0], [0.0, 0.05]]}],
        "polynomial_spring": [{"dofs": ["x1"], "law": [0.0, 0.0, 0.5]}],
    }
    text = ('dofs = [\n  { name = "x1", inertia = "m", unit = "m", description = "mass 1" },\n'
            '  { name = "x2", inertia = "m", unit = "m", description = "mass 2" },\n]\n'
            '[parameters]\nmu = { value = 0.5, unit = "-",  description = "friction coefficient" }\n'
            'm  = { value = 1.0, unit = "kg", description = "masses" }\n'
            '[derived]\nkc = { expression = "0.3 * sqrt(m)", unit = "N/m", description = "coupling" }\n'
            '[[block]]\ndofs = ["x1", "x2"]\nstiffness = [[1.0, "-mu * kc"], ["kc", 1.5]]\n'
            'damping = [[0.05, 0.0], [0.0, 0.05]]\n'
            '[[polynomial_spring]]\ndofs = ["x1"]\nlaw = [0.0, 0.0, 0.5]\n')
    a = whirl.model_from_dict(definition, origin="example")
    b = whirl.Model.from_toml(text, "example")
    assert_same_model(a, b)
    assert a.parameters["kc"].derived and a.parameters["kc"].value == 0.3
    # Closed form of the class (docs/model.md): mu0 = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2.
    mu0 = (((1.0 - 1.5) / 2) ** 2 + 0.05 ** 2 * (1.0 + 1.5) / 2) / 0.3 ** 2
    assert whirl.hopf(a).critical_value == pytest.approx(mu0, rel=1e-9)


def test_dict_errors():
    with pytest.raises(ValueError, match=r"<dict model>"):
        whirl.model_from_dict({"dofs": [{"name": "x", "inertia": 1.0}], "spring": [{"dofs": ["y"], "stiffness": 1.0}]})
    with pytest.raises(TypeError, match="parameters.k.value has a value of type NoneType"):
        whirl.model_from_dict({"parameters": {"k": {"value": None}}})


def test_toml_text_and_file_hash():
    with open(model_file("brake-sinou2004")) as f:
        text = f.read()
    a = whirl.Model.from_toml(text, "brake.toml")
    b = whirl.load_model("brake-sinou2004")
    assert a.source_hash == b.source_hash  # FNV-1a 64 of the same bytes
    assert a.model_hash == whirl.hopf(b).to_dict()["whirl"]["model_hash"] == f"fnv1a64:{a.source_hash:016x}"


def test_parameters_and_overrides(brake):
    p = brake.parameters
    assert p["P"].value == 1e6 and p["P"].unit == "Pa" and not p["P"].derived
    assert any(x.derived for x in p.values())
    changed = brake.with_parameters(P=1.5e6, mu=0.42)
    assert brake.parameters["P"].value == 1e6  # the original is unchanged
    assert changed.parameter("P") == 1.5e6 and changed.overrides == {"mu": 0.42, "P": 1.5e6}
    expected = cli_json("hopf", "--set", "P=1.5e6")
    got = whirl.hopf(brake.with_parameters(P=1.5e6)).to_dict()
    assert got["whirl"] == expected["whirl"] and got["whirl"]["overrides"] == {"P": 1.5e6}
    assert first_difference(got, expected) is None
