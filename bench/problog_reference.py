#!/usr/bin/env python3
"""Expected answers for tests/programs/*.pl, computed by ProbLog 2 itself (the oracle).

For each program given on the command line, writes `atom: probability` lines (12 decimals) in CoCo's
output order: the queries in the order their `query/1` directives appear in the file, the instances of a
non-ground query sorted by their text. When ProbLog reports the evidence as inconsistent (probability 0),
the output is the single line `error: E0403` instead; when it finds a cycle through negation, `error: E0402`;
and when it refuses an annotated disjunction whose
probabilities add up to more than 1, `error: E0204` (the .out convention, see tests/programs.rs).
Probabilities below 1e-6 are written with all their digits. A program whose header has a line
`% problog-prelude: NAME.pl` is given to ProbLog after the file `preludes/NAME.pl` beside it: the
definitions of a builtin CoCo has and ProbLog 2.3 lacks (`aggregate_all/3`), written in ProbLog itself.

    python3 bench/problog_reference.py tests/programs/*.pl          # print to stdout
    python3 bench/problog_reference.py --write tests/programs/*.pl  # write FILE.out next to each FILE

Requires `pip install problog`. Never run it on programs whose answers you want to check against CoCo
without reading the result: this script is the oracle, CoCo's own output is never copied into a .out.
"""

import argparse
import re
import sys
from pathlib import Path

from problog import get_evaluatable
from problog.errors import InconsistentEvidenceError, InvalidValue
from problog.eval_nodes import NegativeCycle
from problog.logic import Clause, Constant, Term, Var
from problog.program import PrologString


def is_instance(general, specific):
    """Whether `specific` (ground) is an instance of `general` (a query, possibly with variables)."""
    bindings = {}

    def walk(pattern, term):
        if isinstance(pattern, Var):
            name = pattern.name
            if name == "_" or name.startswith("_"):
                return True
            if name in bindings:
                return bindings[name] == term
            bindings[name] = term
            return True
        if isinstance(pattern, Constant) or isinstance(term, Constant):
            return pattern == term
        if pattern.functor != term.functor or pattern.arity != term.arity:
            return False
        return all(walk(p, t) for p, t in zip(pattern.args, term.args))

    return walk(general, specific)


def query_terms(text):
    """The arguments of the `query/1` directives and query rules, in file order."""
    queries = []
    for clause in PrologString(text):
        # A query given by a rule, `query(p(X)) :- item(X).`, stands at its place like `query/1`.
        if isinstance(clause, Clause):
            clause = clause.head
        if isinstance(clause, Term) and clause.functor == "query" and clause.arity == 1:
            queries.append(clause.args[0])
    return queries


def atom_text(term):
    """The atom as CoCo prints it: no spaces after commas in arguments and lists, and no quotes around
    an atom that needs none (ProbLog's `csv_load/2` makes its text values quoted atoms, `'alice'`,
    which unify with `alice` and are the same atom to CoCo)."""
    text = str(term).replace(", ", ",")
    return re.sub(r"'([a-z][a-zA-Z0-9_]*)'", r"\1", text)


def probability_text(probability):
    """12 decimals, or every digit (Python's repr) below 1e-6, where 12 decimals would round to 0."""
    if probability == 0.0 or abs(probability) >= 1e-6:
        return f"{probability:.12f}"
    return repr(probability)


def with_prelude(text, directory):
    """The program text ProbLog reads: the named prelude first, when the header names one."""
    for line in text.splitlines():
        if not line.startswith("%"):
            break
        if line.startswith("% problog-prelude:"):
            name = line.split(":", 1)[1].strip()
            return (directory / "preludes" / name).read_text() + "\n" + text
    return text


def reference(text, directory=Path(".")):
    """The expected .out text for a program."""
    try:
        program = PrologString(with_prelude(text, directory))
        results = get_evaluatable().create_from(program).evaluate()
    except InconsistentEvidenceError:
        return "error: E0403\n"
    except NegativeCycle:
        return "error: E0402\n"
    except InvalidValue as error:
        if "annotated disjunction" in str(error):
            return "error: E0204\n"
        raise
    lines = []
    used = set()
    for query in query_terms(text):
        instances = sorted(
            (atom_text(term), probability)
            for term, probability in results.items()
            if is_instance(query, term)
        )
        seen = set()
        for name, probability in instances:
            if name in seen:
                continue
            seen.add(name)
            used.add(name)
            lines.append(f"{name}: {probability_text(probability)}")
    missing = {atom_text(term) for term in results} - used
    if missing:
        raise RuntimeError(f"results not matched to a query: {sorted(missing)}")
    return "".join(line + "\n" for line in lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write FILE.out beside each FILE")
    parser.add_argument("files", nargs="+", type=Path)
    args = parser.parse_args()
    for path in args.files:
        out = reference(path.read_text(), path.parent)
        if args.write:
            path.with_suffix(".out").write_text(out)
            print(f"wrote {path.with_suffix('.out')}", file=sys.stderr)
        else:
            print(f"== {path}")
            sys.stdout.write(out)


if __name__ == "__main__":
    main()
