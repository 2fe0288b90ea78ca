% ProbLog's scopes (`library(scope)`), as clauses. `s1:a` is the term `':'(s1, a)`, and a program's
% clauses `0.3::s1:a.` and `s1:b :- s1:a.` define `':'/2` like any predicate. A program that says
% `:- use_module(library(scope)).` gets these clauses too (without it, only its own), so that a scope
% reaches conjunctions, lists of scopes and every global predicate, with ProbLog's meaning: the same
% solutions, so the same probabilities. docs/notes/problog.md says which programs check them.

%! `Scope:(A, B)`: both parts hold in the scope.
Scope:Goal :- nonvar(Goal), Goal = (First, Second), Scope:First, Scope:Second.

%! `[S1, S2, ...]:Goal`: Goal holds in one of the listed scopes.
Scopes:Goal :- nonvar(Scopes), Scopes = [Scope | _], Scope:Goal.

%! `[S1, S2, ...]:Goal` holds when it holds for the same scopes listed in another order.
Scopes:Goal :- nonvar(Scopes), select(Scope, Scopes, Others), [Scope | Others]:Goal.

%! `Scope:Goal` holds when `[Scope]:Goal` does.
Scope:Goal :- nonvar(Scope), \+ is_list(Scope), [Scope]:Goal.

%! Every scope sees the global predicates and the builtins (`try_call/1`: an undefined one fails).
_:Goal :- nonvar(Goal), try_call(Goal).
