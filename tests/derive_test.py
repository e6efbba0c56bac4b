"""The symbolic model generator: equations, matrices, generality, determinism."""

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from mrgear.derive.codegen import generate, generated_paths, source_hash, stale_models
from mrgear.derive.description import ModelDescriptionError, load_model, shipped_models
from mrgear.derive.lagrange import derive
from mrgear.sim.parameters import load_parameters

S = {name: sp.Symbol(name, real=True) for name in (
    "mp1 mp2 mk1 mk2 M I_pitch I_roll mt1 mt2 mt3 kp1 kp2 cp1 cp2 kk1 kk2 ck1 ck2 ks1 ks2 ks3 "
    "kt1 kt2 kt3 ct1 ct2 ct3 a b d e k l xp1 xp2 xk1 xk2 x theta beta xt1 xt2 xt3 xg1 xg2 xg3 "
    "F_front F_rear_left F_rear_right").split()}
D = {n: sp.Symbol(f"{n}_d", real=True) for n in "xp1 xp2 xk1 xk2 x theta beta xt1 xt2 xt3 xg1 xg2 xg3".split()}
DD = {n: sp.Symbol(f"{n}_dd", real=True) for n in "xp1 xp2 xk1 xk2 x theta beta xt1 xt2 xt3".split()}
globals().update(S)
Ff, Frl, Frr = F_front, F_rear_left, F_rear_right


def paper_equations():
    """Eqs (10)-(19) as printed, with the errata of paper.md §2 applied except in (15).

    Each as lhs - rhs.  paper.md §2.2: ki1 -> kp1 in (10); §2.5: the roll force is
    d F_rl - e F_rr in (16).
    """
    seat1 = xk1 - x + l * theta
    seat1_d = D["xk1"] - D["x"] + l * D["theta"]
    seat2 = xk2 - x + k * theta
    seat2_d = D["xk2"] - D["x"] + k * D["theta"]
    front = x - a * theta - xt1
    rl = x + b * theta - d * beta - xt2
    rr = x + b * theta + e * beta - xt3
    return {
        "xp1": mp1 * DD["xp1"] + kp1 * (xp1 - xk1) + cp1 * (D["xp1"] - D["xk1"]),
        "xp2": mp2 * DD["xp2"] + kp2 * (xp2 - xk2) + cp2 * (D["xp2"] - D["xk2"]),
        "xk1": mk1 * DD["xk1"] + kk1 * seat1 + ck1 * seat1_d - kp1 * (xp1 - xk1) - cp1 * (D["xp1"] - D["xk1"]),
        "xk2": mk2 * DD["xk2"] + kk2 * seat2 + ck2 * seat2_d - kp2 * (xp2 - xk2) - cp2 * (D["xp2"] - D["xk2"]),
        "x": M * DD["x"] + ks1 * front + ks2 * rl + ks3 * rr - kk1 * seat1 - kk2 * seat2
             - ck1 * seat1_d - ck2 * seat2_d - (-Ff - Frr - Frl),
        "theta": I_pitch * DD["theta"] - a * ks1 * front + b * ks2 * rl + b * ks3 * rr
                 - l * kk1 * seat1 - k * kk2 * seat2 - l * ck1 * seat1_d - k * ck2 * seat2_d
                 - (a * Ff - b * Frr - b * Frl),
        "beta": I_roll * DD["beta"] - d * ks2 * rl + e * ks3 * rr - (d * Frl - e * Frr),
        "xt1": mt1 * DD["xt1"] + kt1 * (xt1 - xg1) - ks1 * front + ct1 * (D["xt1"] - D["xg1"]) - Ff,
        "xt2": mt2 * DD["xt2"] + kt2 * (xt2 - xg2) - ks2 * rl + ct2 * (D["xt2"] - D["xg2"]) - Frl,
        "xt3": mt3 * DD["xt3"] + kt3 * (xt3 - xg3) - ks3 * rr + ct3 * (D["xt3"] - D["xg3"]) - Frr,
    }


def derived_residuals(derived):
    return {c.name: eq.lhs - eq.rhs for c, eq in zip(derived.description.coordinates, derived.equations)}


@pytest.mark.slow  # the aircraft's derivation (the derived fixture) and simplify per row
@pytest.mark.parametrize("coordinate", ["xp1", "xp2", "xk1", "xk2", "x", "beta", "xt1", "xt2", "xt3"])
def test_derived_equation_equals_paper_with_errata(derived, coordinate):
    assert sp.simplify(derived_residuals(derived)[coordinate] - paper_equations()[coordinate]) == 0


@pytest.mark.slow  # the aircraft's derivation
def test_eq15_differs_exactly_in_the_seat_terms(derived):
    """paper.md §2.3: Lagrange gives + l kk1 (...) + k kk2 (...) (and ck1, ck2) where (15) prints minus."""
    seat_terms = (l * kk1 * (xk1 - x + l * theta) + k * kk2 * (xk2 - x + k * theta)
                  + l * ck1 * (D["xk1"] - D["x"] + l * D["theta"]) + k * ck2 * (D["xk2"] - D["x"] + k * D["theta"]))
    difference = derived_residuals(derived)["theta"] - paper_equations()["theta"]
    assert sp.simplify(difference - 2 * seat_terms) == 0
    assert sp.simplify(difference) != 0


@pytest.mark.slow  # the aircraft's derivation
def test_roll_force_follows_geometry(derived):
    """paper.md §2.5: rear-left at -d, so Q_beta = d F_rl - e F_rr."""
    eq = dict(zip([c.name for c in derived.description.coordinates], derived.equations))["beta"]
    assert sp.simplify(eq.rhs - (d * Frl - e * Frr)) == 0


@pytest.mark.slow  # the aircraft's derivation
def test_matrices_symmetric_and_definite(derived, model):
    assert derived.mass.is_symmetric() and derived.damping.is_symmetric() and derived.stiffness.is_symmetric()
    assert np.all(np.linalg.eigvalsh(model.M) > 0)
    assert np.min(np.linalg.eigvalsh(model.K)) > -1e-9 * np.max(np.abs(model.K))
    assert np.min(np.linalg.eigvalsh(model.C)) > -1e-9 * np.max(np.abs(model.C))
    np.testing.assert_array_equal(model.K, model.K.T)
    np.testing.assert_array_equal(model.C, model.C.T)


def test_force_input_is_minus_stroke_transpose(model):
    """Virtual work: Q = -F ds/dq, so B_F = -S^T exactly."""
    np.testing.assert_array_equal(model.B_F, -model.S.T)


def test_quarter_car_frequencies_match_closed_form():
    p = load_parameters(model="quarter_car")
    m = p.numeric()
    ms, mu, ks, kt = (p.values[n] for n in ("ms", "mu", "ks", "kt"))
    # det(K - w^2 M) = 0: ms mu w^4 - (ks mu + (ks + kt) ms) w^2 + ks kt = 0
    A, B, C = ms * mu, ks * mu + (ks + kt) * ms, ks * kt
    w2 = np.sort([(B - np.sqrt(B * B - 4 * A * C)) / (2 * A), (B + np.sqrt(B * B - 4 * A * C)) / (2 * A)])
    from mrgear.analysis.modal import natural_frequencies
    np.testing.assert_allclose(natural_frequencies(m).omega, np.sqrt(w2), rtol=1e-12)


def test_quarter_car_equations_by_hand():
    qc = derive(load_model("quarter_car"))
    zs, zu, zr = (sp.Symbol(n, real=True) for n in ("zs", "zu", "zr"))
    zs_d, zu_d, zr_d = (sp.Symbol(f"{n}_d", real=True) for n in ("zs", "zu", "zr"))
    zs_dd, zu_dd = (sp.Symbol(f"{n}_dd", real=True) for n in ("zs", "zu"))
    ms, mu, ks, cs, kt, ct, F = (sp.Symbol(n, real=True) for n in ("ms", "mu", "ks", "cs", "kt", "ct", "F_mr"))
    expected = [ms * zs_dd + ks * (zs - zu) + cs * (zs_d - zu_d) + F,
                mu * zu_dd - ks * (zs - zu) - cs * (zs_d - zu_d) + kt * (zu - zr) + ct * (zu_d - zr_d) - F]
    for eq, exp in zip(qc.equations, expected):
        assert sp.simplify(eq.lhs - eq.rhs - exp) == 0


def test_generated_code_is_fresh():
    assert stale_models() == [], "generated/ is stale: run `make derive`"


@pytest.mark.parametrize("name", [pytest.param("aircraft10", marks=pytest.mark.slow), "quarter_car",
                                  pytest.param("aircraft10_mr_seat", marks=pytest.mark.slow)])  # a minute each
def test_generation_is_deterministic_and_matches_committed(tmp_path, name):
    written = generate(name, tmp_path)
    assert len(written) == 2
    committed = generated_paths(name)
    assert (tmp_path / f"{name}.py").read_text() == committed.module.read_text()
    assert (tmp_path / f"{name}_equations.md").read_text() == committed.equations.read_text()
    assert generate(name, tmp_path) == []  # unchanged content is not rewritten


@pytest.mark.slow  # derives the aircraft twice
def test_stale_module_is_detected(tmp_path):
    for name in shipped_models():
        generate(name, tmp_path)
    assert stale_models(tmp_path) == []
    module = tmp_path / "quarter_car.py"
    module.write_text(module.read_text().replace(source_hash(load_model("quarter_car")), "0" * 64))
    assert stale_models(tmp_path) == ["quarter_car"]


def test_generated_header_names_generator_hash_and_sympy():
    text = generated_paths("aircraft10").module.read_text()
    head = text.split('"""')[1]
    assert "DO NOT EDIT" in head and "derive/codegen.py" in head
    assert source_hash(load_model("aircraft10")) in head and f"SymPy:       {sp.__version__}" in head


def test_bad_model_description_is_reported(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(load_model("quarter_car").source.read_text().replace('between = ["zs", "zu"]', 'between = ["zs", "nowhere"]', 1))
    with pytest.raises(ModelDescriptionError, match=r"\[\[spring\]\] .suspension.: unknown endpoint\(s\) \[.nowhere.\]"):
        load_model(bad)


def _edited(tmp_path, old, new, count=1):
    text = load_model("quarter_car").source.read_text()
    assert old in text
    path = tmp_path / "edited.toml"
    path.write_text(text.replace(old, new, count))
    return path


@pytest.mark.parametrize("old,new,message", [
    ('stiffness = "ks"', 'stifness = "ks"', r"\[\[spring\]\] 'suspension': missing key\(s\) \['stiffness'\]"),
    ('stiffness = "ks"', 'stiffness = "ks"\ncubic = "1e9"', r"\[\[spring\]\] 'suspension': unknown key\(s\) \['cubic'\]"),
    ('name = "quarter_car"', 'name = "quarter_car"\nversion = "2"', r"\[model\]: unknown key\(s\) \['version'\]"),
    ('role = "heave"', 'role = "bouncy"', r"\[\[coordinate\]\] 'zs': role = 'bouncy': must be one of"),
    ('[[force]]\nname = "mr"', '[[force]]\nname = "mr"\ninput = "runway"', r"input = 'runway' is not a declared"),
    ('[[coordinate]]\nname = "zs"', '[[coordinate]]\nname = "import"', r"name 'import' must be a Python-style identifier"),
])
def test_every_table_refuses_unknown_or_bad_keys(tmp_path, old, new, message):
    path = _edited(tmp_path, old, new)
    with pytest.raises(ModelDescriptionError, match=message) as info:
        load_model(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("expr,message", [
    ("zs*zu", r"not linear in the coordinates: term zs\*zu"),
    ("sin(zs)", r"not linear in the coordinates: term sin\(zs\)"),
    ("zs**2 + zs", r"not linear in the coordinates: term zs\*\*2"),
    ("zs + 0.1", r"constant offset 0.1"),
    ("zs + ks", r"constant offset ks"),
])
def test_nonlinear_points_and_offsets_are_refused(tmp_path, expr, message):
    text = load_model("quarter_car").source.read_text() + f'\n[[point]]\nname = "probe"\nexpr = "{expr}"\n'
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(ModelDescriptionError, match=r"\[\[point\]\] 'probe': expr = .*" + message):
        load_model(path)


@pytest.mark.parametrize("attack", [
    "__import__('os').system('touch /tmp/pwned') or zs",
    "zs.__class__",
    "(lambda: zs)()",
    "[q for q in (zs,)][0]",
    "globals()",
    "open('/etc/passwd')",
    "zs if zs else zu",
    "'zs'",
    "zs[0]",
    "{}.get('zs')",
    "zs; zu",
])
def test_expressions_are_data_not_code(tmp_path, attack):
    """Attributes, imports, calls, lambdas, comprehensions: refused before SymPy sees them, naming the element."""
    from mrgear.derive.expressions import ExpressionError, parse
    import sympy as sp

    with pytest.raises(ExpressionError):
        parse(attack, {"zs": sp.Symbol("zs"), "zu": sp.Symbol("zu")})
    text = load_model("quarter_car").source.read_text() + f'\n[[point]]\nname = "probe"\nexpr = "{attack}"\n'
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(ModelDescriptionError, match=r"\[\[point\]\] 'probe'"):
        load_model(path)
    assert not Path("/tmp/pwned").exists()


def test_whitelisted_expression_parses_exactly():
    from mrgear.derive.expressions import parse
    import sympy as sp

    x, t, b = sp.symbols("x theta b")
    assert parse("x + b*theta - 2**-1*(x)", {"x": x, "theta": t, "b": b}) == x / 2 + b * t
    assert parse("sqrt(b)", {"b": b}) == sp.sqrt(b)


@pytest.mark.slow  # derives the aircraft once
def test_derive_is_a_hash_check_when_fresh(tmp_path):
    import time

    generate("aircraft10", tmp_path)
    t0 = time.perf_counter()
    assert generate("aircraft10", tmp_path) == []
    assert time.perf_counter() - t0 < 0.5  # no SymPy derivation: the hash decides


def test_the_quick_freshness_check_agrees_with_the_full_one(tmp_path, monkeypatch):
    """derive.freshness answers "is the generated module current?" without SymPy; it must agree with codegen."""
    from mrgear.derive import codegen, freshness
    from mrgear.derive.description import load_model

    assert freshness.GENERATOR_FILES == codegen._GENERATOR_FILES
    for name in ("quarter_car", "aircraft10"):
        desc = load_model(name)
        assert freshness.source_hash_of(desc.source) == codegen.source_hash(desc)
        assert freshness.current_model_name(name) == name
    monkeypatch.setenv("MRGEAR_GENERATED_DIR", str(tmp_path / "gen"))
    model = tmp_path / "mine.toml"
    model.write_text((Path(__file__).resolve().parent.parent / "derive/models/quarter_car.toml").read_text().replace('"quarter_car"', '"mine"'))
    assert freshness.current_model_name(model) is None  # not derived yet
    codegen.generate(model)
    assert freshness.current_model_name(model) == "mine"
    model.write_text(model.read_text().replace('label = "body"', 'label = "car body"'))
    assert freshness.current_model_name(model) is None  # edited since: the full check says why
    assert freshness.current_model_name(tmp_path / "missing.toml") is None
