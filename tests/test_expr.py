"""The expression language: parsing, precedence, checking, and batch evaluation against a
scalar reference evaluator written here (independent of graphrt's numpy closures)."""
from __future__ import annotations

import ast
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.document import expr as E
from graphrt.document.limits import Limits
from graphrt.document.reader import read_document

B = 6
NUMERIC = ("speed", "turn", "count")          # count is an int parameter
BOOLEAN = ("armed", "landing")
TYPES = {"speed": "float", "turn": "float", "count": "int", "armed": "bool", "landing": "bool"}


# -- a scalar reference evaluator over a tuple tree ---------------------------------------

def _nan_max(a, b):
    return math.nan if math.isnan(a) or math.isnan(b) else max(a, b)


def _nan_min(a, b):
    return math.nan if math.isnan(a) or math.isnan(b) else min(a, b)


def _div(a, b):
    if b == 0:
        if a == 0 or math.isnan(a):
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def _mod(a, b):
    if b == 0 or math.isinf(a) or math.isnan(a) or math.isnan(b):
        return math.nan
    r = math.fmod(a, b)
    if r == 0:
        return math.copysign(0.0, b)     # floored modulo: a zero takes the divisor's sign
    if (r < 0) != (b < 0):
        r += b
    return r


def _pow(a, b):
    """math.pow with IEEE overflow (numpy gives ±inf where math.pow raises)."""
    try:
        return math.pow(a, b)
    except OverflowError:
        odd = float(b).is_integer() and int(b) % 2 == 1
        return math.copysign(math.inf, a) if odd else math.inf


def _smoothstep(e0, e1, x):
    if e1 == e0:
        return 1.0 if x >= e0 else 0.0
    t = _div(x - e0, e1 - e0)
    if math.isnan(t):
        return math.nan
    t = min(max(t, 0.0), 1.0)
    return t * t * (3 - 2 * t)


FUNCS = {
    "clamp": lambda x, lo, hi: _nan_min(_nan_max(x, lo), hi),
    "min": lambda *a: _fold(_nan_min, a), "max": lambda *a: _fold(_nan_max, a),
    "abs": abs, "lerp": lambda t, a, b: a + (b - a) * t, "smoothstep": _smoothstep,
}


def _fold(f, args):
    out = args[0]
    for a in args[1:]:
        out = f(out, a)
    return out


def reference(tree, env):
    """Evaluate a tuple tree ('num', v) / ('name', n) / (op, a, b) / ('call', f, args) on scalars."""
    kind = tree[0]
    if kind == "num":
        return tree[1]
    if kind == "name":
        return env[tree[1]]
    if kind == "neg":
        # Arithmetic is float64 (an int parameter is converted first): -count at count = 0
        # is -0.0, and 1 / -0.0 is -inf.
        return -float(reference(tree[1], env))
    if kind == "not":
        return not reference(tree[1], env)
    if kind == "call":
        return FUNCS[tree[1]](*[reference(a, env) for a in tree[2]])
    a, b = reference(tree[1], env), reference(tree[2], env)
    a_num = float(a) if not isinstance(a, bool) else a
    b_num = float(b) if not isinstance(b, bool) else b
    return {
        "+": lambda: a_num + b_num, "-": lambda: a_num - b_num, "*": lambda: a_num * b_num,
        "/": lambda: _div(a_num, b_num), "%": lambda: _mod(a_num, b_num),
        "**": lambda: _pow(a_num, b_num),
        "<": lambda: a < b, "<=": lambda: a <= b, ">": lambda: a > b, ">=": lambda: a >= b,
        "==": lambda: a == b, "!=": lambda: a != b,
        "and": lambda: a and b, "or": lambda: a or b,
    }[kind]()


def render(tree) -> str:
    kind = tree[0]
    if kind == "num":
        return repr(tree[1]) if not isinstance(tree[1], bool) else str(tree[1]).lower()
    if kind == "name":
        return tree[1]
    if kind == "neg":
        return f"(-{render(tree[1])})"
    if kind == "not":
        return f"(not {render(tree[1])})"
    if kind == "call":
        return f"{tree[1]}({', '.join(render(a) for a in tree[2])})"
    return f"({render(tree[1])} {kind} {render(tree[2])})"


numbers = st.one_of(st.integers(-5, 5).map(float),
                    st.floats(-10, 10, allow_nan=False).map(lambda v: round(v, 2)))
num_leaf = st.one_of(numbers.map(lambda v: ("num", abs(v))),   # literals are unsigned
                     st.sampled_from(NUMERIC).map(lambda n: ("name", n)))


def num_tree(children):
    return st.one_of(
        st.tuples(st.sampled_from(["+", "-", "*", "/", "%"]), children, children),
        st.tuples(st.just("neg"), children),
        st.tuples(st.just("**"), st.tuples(st.just("call"), st.just("abs"),
                                           st.tuples(children)),
                  st.integers(0, 3).map(lambda k: ("num", float(k)))),
        st.tuples(st.just("call"), st.just("clamp"), st.tuples(children, children, children)),
        st.tuples(st.just("call"), st.sampled_from(["min", "max"]),
                  st.lists(children, min_size=2, max_size=4).map(tuple)),
        st.tuples(st.just("call"), st.just("abs"), st.tuples(children)),
        st.tuples(st.just("call"), st.sampled_from(["lerp", "smoothstep"]),
                  st.tuples(children, children, children)),
    )


num_exprs = st.recursive(num_leaf, num_tree, max_leaves=12)
bool_leaf = st.one_of(st.sampled_from(BOOLEAN).map(lambda n: ("name", n)),
                      st.booleans().map(lambda v: ("num", v)),
                      st.tuples(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), num_exprs, num_exprs))
bool_exprs = st.recursive(bool_leaf, lambda c: st.one_of(
    st.tuples(st.sampled_from(["and", "or"]), c, c), st.tuples(st.just("not"), c),
    st.tuples(st.sampled_from(["==", "!="]), c, c)), max_leaves=6)


def environment(rng_values):
    speed, turn, count, armed, landing = rng_values
    return {"speed": np.array(speed), "turn": np.array(turn), "count": np.array(count, dtype=np.int64),
            "armed": np.array(armed), "landing": np.array(landing)}


envs = st.tuples(
    st.lists(st.floats(-8, 8, allow_nan=False), min_size=B, max_size=B),
    st.lists(st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0, 2.0]), min_size=B, max_size=B),
    st.lists(st.integers(-3, 3), min_size=B, max_size=B),
    st.lists(st.booleans(), min_size=B, max_size=B),
    st.lists(st.booleans(), min_size=B, max_size=B),
).map(environment)


def compare(tree, env):
    text = render(tree)
    parsed = E.parse(text)
    kind, problems = E.check(parsed, TYPES)
    assert problems == [], (text, problems)
    evaluator = E.compile_expr(parsed)
    got = np.asarray(evaluator(env, batch=B))
    want = np.array([reference(tree, {k: v[i].item() for k, v in env.items()}) for i in range(B)])
    assert got.shape == (B,)
    if kind == "bool":
        assert got.dtype == np.bool_
        np.testing.assert_array_equal(got, want.astype(bool), err_msg=text)
    else:
        assert got.dtype == np.float64
        np.testing.assert_allclose(got, want.astype(float), rtol=1e-9, atol=1e-12,
                                   equal_nan=True, err_msg=text)
    assert set(evaluator.names) <= set(TYPES)
    assert evaluator.names == tuple(sorted(E.names(parsed)))


@settings(max_examples=150, deadline=None)
@given(num_exprs, envs)
def test_numeric_expressions_match_the_scalar_reference(tree, env):
    compare(tree, env)


@settings(max_examples=100, deadline=None)
@given(bool_exprs, envs)
def test_boolean_expressions_match_the_scalar_reference(tree, env):
    compare(tree, env)


# -- precedence: unparenthesised text against Python's own grammar -------------------------

def _eval_python_ast(node, env):
    """Scalar evaluation of a Python `ast` tree (Python's parser as the precedence oracle)."""
    if isinstance(node, ast.Expression):
        return _eval_python_ast(node.body, env)
    if isinstance(node, ast.Constant):
        return float(node.value) if not isinstance(node.value, bool) else node.value
    if isinstance(node, ast.Name):
        return {"true": True, "false": False}.get(node.id, env.get(node.id))
    if isinstance(node, ast.UnaryOp):
        value = _eval_python_ast(node.operand, env)
        return -value if isinstance(node.op, ast.USub) else +value if isinstance(node.op, ast.UAdd) else not value
    if isinstance(node, ast.BinOp):
        ops = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Mod: "%", ast.Pow: "**"}
        return reference((ops[type(node.op)], ("num", _eval_python_ast(node.left, env)),
                          ("num", _eval_python_ast(node.right, env))), {})
    if isinstance(node, ast.BoolOp):
        values = [_eval_python_ast(v, env) for v in node.values]
        return all(values) if isinstance(node.op, ast.And) else any(values)
    if isinstance(node, ast.Compare):
        assert len(node.ops) == 1
        ops = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}
        return reference((ops[type(node.ops[0])], ("num", _eval_python_ast(node.left, env)),
                          ("num", _eval_python_ast(node.comparators[0], env))), {})
    raise AssertionError(ast.dump(node))


flat_operand = st.one_of(st.integers(0, 9).map(str), st.just("speed"), st.just("-speed"),
                         st.just("-2"))


@st.composite
def flat_arithmetic(draw):
    parts = [draw(flat_operand)]
    for _ in range(draw(st.integers(1, 6))):
        parts += [draw(st.sampled_from(["+", "-", "*", "/", "%"])), draw(flat_operand)]
    return " ".join(parts)


@st.composite
def flat_logic(draw):
    parts = []
    for i in range(draw(st.integers(1, 4))):
        if i:
            parts.append(draw(st.sampled_from(["and", "or"])))
        if draw(st.booleans()):
            parts.append("not")
        parts += [draw(flat_arithmetic()), draw(st.sampled_from(["<", ">=", "==", "!="])),
                  draw(flat_arithmetic())]
    return " ".join(parts)


@settings(max_examples=150, deadline=None)
@given(st.one_of(flat_arithmetic(), flat_logic()), st.floats(-5, 5, allow_nan=False))
def test_precedence_matches_pythons(text, speed):
    want = _eval_python_ast(ast.parse(text, mode="eval"), {"speed": speed})
    got = E.compile_expr(E.parse(text))({"speed": np.array([speed])}, batch=1)[0]
    if isinstance(want, bool):
        assert bool(got) == want, text
    else:
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12, equal_nan=True, err_msg=text)


@pytest.mark.parametrize("text, tree", [
    ("1 + 2 * 3", "(1.0 + (2.0 * 3.0))"),
    ("-2 ** 2", "(-(2.0 ** 2.0))"),
    ("2 ** 3 ** 2", "(2.0 ** (3.0 ** 2.0))"),
    ("2 ** -1", "(2.0 ** (-1.0))"),
    ("a - b - c", "((a - b) - c)"),
    ("a / b * c", "((a / b) * c)"),
    ("not a == b", "(not (a == b))"),
    ("a or b and c", "(a or (b and c))"),
    ("not not a", "(not (not a))"),
    ("x < 1 == y", None),
    ("clamp((speed - 1.4) / 2.0, 0, 1)", "clamp(((speed - 1.4) / 2.0), 0.0, 1.0)"),
    ("lerp(t, a, b)", "lerp(t, a, b)"),
])
def test_precedence_table(text, tree):
    if tree is None:
        with pytest.raises(E.ExprError) as info:
            E.parse(text)
        assert info.value.code == "expr-syntax" and "chain" in info.value.message
    else:
        assert E.unparse(E.parse(text)) == tree


@pytest.mark.parametrize("text, code, column, words", [
    ("1 +", "expr-syntax", 4, "ends too soon"),
    ("(speed", "expr-syntax", 7, "expected ')'"),
    ("speed turn", "expr-syntax", 7, "expected an operator"),
    ("speed && armed", "expr-syntax", 7, "&&"),
    ("a = 1", "expr-syntax", 3, "'='"),
    ("2speed", "expr-syntax", 1, "cannot run into a name"),
    ("speed $ 2", "expr-syntax", 7, "unexpected character '$'"),
    ("clamp(speed, 0 1)", "expr-syntax", 16, "expected ',' or ')'"),
    ("", "expr-syntax", 1, "empty"),
    ("speed)", "expr-syntax", 6, "unmatched ')'"),
    ("True", "expr-syntax", 1, "not a value"),
])
def test_parse_errors_carry_the_column(text, code, column, words):
    with pytest.raises(E.ExprError) as info:
        E.parse(text)
    assert (info.value.code, info.value.column) == (code, column)
    assert words in info.value.message


def test_nesting_and_length_limits_are_errors_not_recursion():
    with pytest.raises(E.ExprError) as info:
        E.parse("(" * 5000 + "1" + ")" * 5000)
    assert info.value.code == "expr-too-long"
    with pytest.raises(E.ExprError) as info:
        E.parse("-" * 5000 + "1")
    assert info.value.code in ("expr-too-long",)
    with pytest.raises(E.ExprError) as info:
        E.parse("1" + " + 1" * 1000, Limits(max_expression=100))
    assert info.value.code == "expr-too-long"
    assert E.compile_expr("(" * 60 + "1" + ")" * 60).constant == 1.0


@pytest.mark.parametrize("text, expected, codes", [
    ("speed + armed", None, ["expr-type"]),
    ("sped * 2", None, ["unknown-name"]),
    ("clamp(speed, 0)", None, ["expr-arity"]),
    ("clip(speed)", None, ["unknown-function"]),
    ("speed", "bool", ["expr-type"]),
    ("speed > 1", "float", ["expr-type"]),
    ("armed and speed", None, ["expr-type"]),
    ("not speed", None, ["expr-type"]),
    ("armed == speed", None, ["expr-type"]),
    ("time_in_state > 1", None, ["unknown-name"]),
    ("min", None, ["unknown-name"]),
    ("count / 2 + speed", "float", []),
    ("armed == landing or count > 2", "bool", []),
    ("min(speed, turn, count, 1)", "float", []),
])
def test_check_names_types_and_arity(text, expected, codes):
    _, problems = E.check(E.parse(text), TYPES, expected)
    assert [p.code for p in problems] == codes


def test_check_hints_and_columns():
    _, problems = E.check(E.parse("1 + sped"), TYPES)
    assert problems[0].hint == "did you mean 'speed'?" and problems[0].column == 5
    _, problems = E.check(E.parse("clmap(speed, 0, 1)"), TYPES)
    assert problems[0].hint == "did you mean 'clamp'?" and problems[0].column == 1
    kind, problems = E.check(E.parse("time_in_state > 1 and phase < 0.5"), {**TYPES, **E.MACHINE_NAMES})
    assert (kind, problems) == ("bool", [])


def test_check_value_points_into_the_file():
    text = 'graphrt: 1\nnodes:\n  g: {type: dissolve, a: x, b: y, t: "clamp((sped - 1) / 2, 0, 1)"}\noutput: g\n'
    result = read_document(text, filename="g.yaml")
    value = result.document.nodes["g"].t
    path = ("nodes", "g", "t")
    tree, kind, diags = E.check_value(value, TYPES, "float", file="g.yaml", marks=result.marks, path=path)
    assert kind == "float" and len(diags) == 1
    line = text.splitlines()[2]
    assert (diags[0].line, diags[0].column) == (3, line.index("sped") + 1)
    assert diags[0].format().startswith(f"g.yaml:3:{line.index('sped') + 1}: error[unknown-name]")
    _, _, diags = E.check_value("clamp(speed,", TYPES, file="g.yaml", marks=result.marks, path=path)
    assert diags[0].code == "expr-syntax" and diags[0].line == 3


def test_constants_fold_and_values_pass_through():
    evaluator = E.compile_expr("clamp((3 - 1.4) / 2.0, 0, 1) * 2")
    assert evaluator.is_constant and evaluator.constant == pytest.approx(1.6) and evaluator.names == ()
    assert E.compile_expr(0.25).constant == 0.25 and E.compile_expr(True).constant is True
    assert E.compile_expr(3).constant == 3.0 and isinstance(E.compile_expr(3).constant, float)
    assert E.compile_expr("1 / 0").constant == math.inf
    np.testing.assert_array_equal(E.compile_expr("2 > 1")({}, batch=3), [True, True, True])
    partially = E.compile_expr("speed * (2 + 3)")
    assert not partially.is_constant and partially.names == ("speed",)
    np.testing.assert_allclose(partially({"speed": np.array([1.0, 2.0])}), [5.0, 10.0])


def test_evaluation_is_batchwise_and_accepts_scalars():
    evaluator = E.compile_expr("speed < 0.1 and not armed")
    out = evaluator({"speed": np.array([0.0, 0.05, 1.0, 0.0]), "armed": np.array([False, False, False, True])})
    np.testing.assert_array_equal(out, [True, True, False, False])
    assert bool(evaluator({"speed": 0.0, "armed": False})) is True
    np.testing.assert_array_equal(evaluator({"speed": 0.0, "armed": False}, batch=2), [True, True])
    ints = E.compile_expr("count + 1")({"count": np.array([1, 2], dtype=np.int32)})
    assert ints.dtype == np.float64 and list(ints) == [2.0, 3.0]
    with np.errstate(all="raise"):                  # division by zero never warns or raises
        np.testing.assert_array_equal(E.compile_expr("1 / speed")({"speed": np.array([0.0, 2.0])}), [math.inf, 0.5])
        assert math.isnan(E.compile_expr("speed % 0")({"speed": np.array([1.0])})[0])


def test_smoothstep_lerp_and_clamp_values():
    env = {"x": np.array([-1.0, 0.0, 0.25, 0.5, 1.0, 2.0])}
    np.testing.assert_allclose(E.compile_expr("smoothstep(0, 1, x)")(env), [0, 0, 0.15625, 0.5, 1, 1])
    np.testing.assert_allclose(E.compile_expr("lerp(x, 10, 20)")(env), [0, 10, 12.5, 15, 20, 30])
    np.testing.assert_allclose(E.compile_expr("clamp(x, 0, 1)")(env), [0, 0, 0.25, 0.5, 1, 1])
    np.testing.assert_allclose(E.compile_expr("smoothstep(0.5, 0.5, x)")(env), [0, 0, 0, 1, 1, 1])
