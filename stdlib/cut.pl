% ProbLog's `library(cut)` (a soft cut over indexed clauses), as clauses. The clauses of a predicate
% `r/N+1` are indexed by their first argument; `cut(r(A, B))` tries them in the order of their indices
% (sorted, not in program order) and takes the first that succeeds: each index holds only when no
% earlier index does, whatever the other arguments (`\+` over the whole call). A program gets these
% clauses with `:- use_module(library(cut)).`, as in ProbLog, where `cut/1` is unknown without it.
% The grounder unfolds these three predicates into the calling clause instead of tabling them
% (`compiler/src/ground/reflect.rs`): what `cut(r(A, B))` means depends on which of A and B the call
% binds, so its answers must not be shared between calls.

%! `cut(Call)`: the first of Call's indexed clauses, in index order, that succeeds.
cut(Call) :- cut(Call, _).

%! `cut(Call, Index)`: as `cut(Call)`, with Index the index of the clause that succeeded.
cut(Call, Index) :-
    Call =.. [Name | Arguments],
    Indexed =.. [Name, Index | Arguments],
    all(Index, clause(Indexed, _), Indices),
    sort(Indices, Ordered),
    '$cut_first'(Ordered, Index, Indexed).

% The indexed call at the first index of the list that succeeds, each one tried only when the ones
% before it fail.
'$cut_first'([Index | _], Index, Indexed) :- call(Indexed).
'$cut_first'([Earlier | Later], Index, Indexed) :-
    \+ (Earlier = Index, call(Indexed)),
    '$cut_first'(Later, Index, Indexed).
