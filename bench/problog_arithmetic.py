#!/usr/bin/env python3
"""ProbLog's answers for the arithmetic table: writes tests/arithmetic/problog.tsv (ProbLog is the oracle).

Each row is one expression or goal, run by ProbLog 2 itself in a program of its own:

    is    EXPR   ->  `r(X) :- X is EXPR.`, the answer `int N`, `float F` (Python's repr) or `error`
    goal  GOAL   ->  `t :- GOAL.`, the answer `true`, `false` or `error`

    python3 bench/problog_arithmetic.py            # print the table
    python3 bench/problog_arithmetic.py --write    # write tests/arithmetic/problog.tsv

Requires `pip install problog`. The test `arithmetic/problog` (tests/arithmetic.rs) runs every row through
CoCo and compares; CoCo's own output is never written into the table.
"""

import argparse
import sys
from pathlib import Path

from problog import get_evaluatable
from problog.program import PrologString

# One row per operator and function of docs/language.md's table, with the cases where ProbLog (Python)
# differs from ISO Prolog: signs, rounding ties, integer versus float results, errors.
EXPRESSIONS = [
    "1 + 2", "1 + 2.0", "1.5 + 2.5", "3 - 5", "3 - 5.0", "6 * 7", "6 * 7.0", "- 3", "- 3.5", "+ 4", "- (-2)",
    "6 / 3", "7 / 2", "-7 / 2", "1 / 3", "7.0 / 2", "1 / 0", "1.0 / 0", "1 / 0.0",
    "7 // 2", "-7 // 2", "7 // -2", "-7 // -2", "7.0 // 2", "-7.5 // 2", "7 // 0", "7.5 // 0.0",
    "7 mod 2", "-7 mod 2", "7 mod -2", "-7 mod -2", "7.5 mod 2", "-7.5 mod 2", "7 mod 0", "mod(7, 3)",
    "7 rem 2", "-7 rem 2", "7 rem -2", "7.5 rem 2", "rem(-7, 3)",
    "7 div 2", "-7 div 2", "7 div -2", "div(-9, 4)",
    "2 ** 3", "2 ** 0", "0 ** 0", "2 ** (-1)", "2 ** (-2)", "0 ** (-1)", "(-2) ** 3", "2.0 ** 3", "2 ** 3.0",
    "2 ** 0.5", "4 ** 0.5", "(-8) ** 3", "2 ^ 3", "2 ^ 3.0", "2 ^ (-1)", "2 ** 3 ** 2", "2 ^ 3 ^ 2",
    "exp(2, 3)", "exp(2.0, 0.5)", "exp(0, -1)",
    "5 /\\ 3", "5 \\/ 3", "5 xor 3", "\\ 5", "1 << 4", "-16 >> 2", "5 >> 1", "xor(12, 10)",
    "abs(-3)", "abs(-3.5)", "abs(3)", "sign(-2.5)", "sign(3)", "sign(0)", "sign(0.0)", "sign(4.2)",
    "min(1, 2)", "min(2, 1.0)", "min(1, 1.0)", "min(1.0, 1)", "max(1, 2.0)", "max(3, 2)", "max(2, 2.0)",
    "max(2.0, 2)",
    "round(2.5)", "round(3.5)", "round(-2.5)", "round(-3.5)", "round(2.4)", "round(2.6)", "round(7)",
    "round(0.5)", "round(1.5)",
    "floor(2.7)", "floor(-2.7)", "floor(3)", "ceiling(2.1)", "ceiling(-2.1)", "ceiling(4)",
    "truncate(2.7)", "truncate(-2.7)", "integer(2.7)", "integer(-2.7)", "integer(2.5)", "integer(5)",
    "float(3)", "float(2.5)", "float_integer_part(2.75)", "float_integer_part(-2.75)",
    "float_fractional_part(2.75)", "float_fractional_part(-2.5)", "float_fractional_part(3)",
    "sqrt(4)", "sqrt(2)", "sqrt(-1)", "exp(1)", "exp(0)", "log(1)", "log(e)", "log(0)", "log(-1)",
    "log10(1000)", "log10(2)", "sin(0)", "sin(pi / 2)", "cos(pi)", "tan(0.5)", "asin(1)", "asin(2)",
    "acos(0.5)", "atan(1)", "atan(1, 2)", "atan2(1, 2)", "atan2(-1, -1)",
    "sinh(1)", "cosh(1)", "tanh(0.5)", "asinh(1)", "acosh(2)", "acosh(0.5)", "atanh(0.5)", "atanh(1)",
    "gamma(5)", "gamma(0.5)", "gamma(0)", "gamma(-1)", "gamma(-1.5)", "lgamma(10)", "lgamma(0.5)",
    "lgamma(0)", "erf(0.5)", "erf(-1)", "erfc(0.5)", "erfc(2)",
    "pi", "e", "epsilon", "inf", "-inf", "nan",
    "0.1 + 0.2", "1.0e-20 * 1", "0.1 * 3", "1 / 3 * 3", "2 / 3", "100000000000000000.0 * 10",
    "12345678.9 * 1000", "0.0001 * 1", "0.00001 * 1", "1.0e15 + 0.3", "1.0e16 * 1",
    "3 + 4 * 2", "(3 + 4) * 2", "10 - 4 - 3", "2 * 3 / 4", "100 / 10 / 5", "17 mod 5 * 2",
    "foo + 1", "1 + a",
]

GOALS = [
    "X is 6 / 3, X = 2", "X is 6 / 3, X = 2.0", "X is 4 // 2, X = 2", "X is 2 ** 3, X = 8",
    "X is 2 ** 3, X == 8.0", "2 =:= 6 / 3", "1 =:= 1.0", "1 =\\= 1.0", "X is 0.1 + 0.2, X == 0.3",
    "0.1 + 0.2 =:= 0.3", "0.1 + 0.2 > 0.3", "X is 0.1 + 0.2, X =:= 0.3", "1 < 2.5", "2.5 =< 2",
    "3 >= 3.0", "-1 > -2", "X is max(2, 2.0), X == 2", "X is min(1.0, 1), X == 1.0",
    "X is round(2.5), X == 2", "X is integer(2.5), X == 2", "X is 7 mod -2, X == -1",
    "X is -7 // 2, X == -4", "X is sign(-2.5), X == -1", "X = 1, X == 1.0",
    "1 < a", "X < 1",
]


def run(program):
    """ProbLog's answers (term text -> probability) for a program, or None when ProbLog fails."""
    try:
        return {
            str(term): probability
            for term, probability in get_evaluatable()
            .create_from(PrologString(program))
            .evaluate()
            .items()
        }
    except Exception:  # noqa: BLE001 -- every ProbLog failure is the answer `error`
        return None


def expression_row(expr):
    results = run(f"r(X) :- X is {expr}.\nquery(r(_)).\n")
    if results is None:
        return "error"
    found = [term for term, probability in results.items() if probability > 0.5]
    if len(found) != 1:
        return "error"
    value = found[0][len("r(") : -1]
    kind = "int" if value.lstrip("-").isdigit() else "float"
    return f"{kind} {value}"


def goal_row(goal):
    results = run(f"t :- {goal}.\nquery(t).\n")
    if results is None:
        return "error"
    return "true" if results.get("t", 0.0) > 0.5 else "false"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write tests/arithmetic/problog.tsv")
    args = parser.parse_args()
    lines = ["# kind\texpression or goal\tProbLog's answer (bench/problog_arithmetic.py; do not edit)"]
    lines += [f"is\t{expr}\t{expression_row(expr)}" for expr in EXPRESSIONS]
    lines += [f"goal\t{goal}\t{goal_row(goal)}" for goal in GOALS]
    text = "".join(line + "\n" for line in lines)
    if args.write:
        target = Path(__file__).resolve().parent.parent / "tests/arithmetic/problog.tsv"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
        print(f"wrote {target}", file=sys.stderr)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
