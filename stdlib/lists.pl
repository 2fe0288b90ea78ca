% The list and apply libraries (ProbLog's `library(lists)` and `library(apply)`), as clauses.
% A program gets the predicates of this file it calls and does not define itself (with or without
% `:- use_module(library(...))`); `member/2`, `append/3`, `length/2`, `nth0/3`, `nth1/3`, `reverse/2`,
% `memberchk/2`, `sum_list/2`, `max_list/2` and `min_list/2` are builtins of the prelude. Each clause
% set has ProbLog's meaning (the same solutions, so the same probabilities over probabilistic goals);
% helpers are named `'$lists_...'`. docs/notes/problog.md says which ProbLog programs check them.

% library(lists)

%! `append(ListOfLists, List)`: List is the concatenation of the lists in ListOfLists.
append([], []).
append([L | Ls], As) :- append(Ls, Ws), append(L, Ws, As).

%! `prefix(Part, Whole)`: Part is a prefix of the list Whole.
prefix(Part, Whole) :- append(Part, _, Whole).

%! `select(X, List, Rest)`: X is an element of List and Rest is List without that occurrence.
select(X, [X | Tail], Tail).
select(X, [Head | Tail], [Head | Rest]) :- select(X, Tail, Rest).

%! `selectchk(X, List, Rest)`: the first element of List that unifies with X removed (one solution).
selectchk(X, [X | Tail], Tail).
selectchk(X, [Head | Tail], [Head | Rest]) :- X \= Head, selectchk(X, Tail, Rest).

%! `select(X, Xs, Y, Ys)`: Ys is Xs with one occurrence of X replaced by Y.
select(X, [X | Tail], Y, [Y | Tail]).
select(X, [Head | Xs], Y, [Head | Ys]) :- select(X, Xs, Y, Ys).

%! `selectchk(X, Xs, Y, Ys)`: like `select/4`, for the first place where X and Y fit only.
selectchk(X, [X | Tail], Y, [Y | Tail]).
selectchk(X, [Head | Xs], Y, [Other | Ys]) :-
    \+ (Head = X, Other = Y),
    selectchk(X, Xs, Y, Ys).

%! `nextto(X, Y, List)`: Y follows X directly in List.
nextto(X, Y, [X, Y | _]).
nextto(X, Y, [_ | Tail]) :- nextto(X, Y, Tail).

%! `delete(List, Elem, Rest)`: Rest is List without the elements that unify with Elem.
delete([], _, []).
delete([Head | Tail], Elem, [Head | Rest]) :- Elem \= Head, delete(Tail, Elem, Rest).
delete([Head | Tail], Elem, Rest) :- \+ Elem \= Head, delete(Tail, Elem, Rest).

%! `nth0(I, List, X, Rest)`: X is at 0-based index I of List; Rest is List without it.
nth0(0, [X | Rest], X, Rest).
nth0(I, [Head | Tail], X, [Head | Rest]) :-
    length(Tail, N),
    between(1, N, I),
    J is I - 1,
    nth0(J, Tail, X, Rest).

%! `nth1(I, List, X, Rest)`: X is at 1-based index I of List; Rest is List without it.
nth1(I, List, X, Rest) :- J is I - 1, nth0(J, List, X, Rest).

%! `last(List, X)`: X is the last element of List.
last(List, X) :- append(_, [X], List).

%! `proper_length(List, N)`: List is a proper list with N elements.
proper_length(List, N) :- is_list(List), length(List, N).

%! `same_length(A, B)`: the lists A and B have the same length.
same_length(A, B) :- length(A, N), length(B, N).

%! `permutation(List, Perm)`: Perm is a permutation of List.
permutation([], []).
permutation([X | Xs], [Y | Ys]) :- select(Y, [X | Xs], Rest), permutation(Rest, Ys).

%! `flatten(Nested, Flat)`: Flat holds the non-list elements of the nested list Nested, in order.
flatten(Nested, Flat) :- '$lists_flatten'(Nested, [], Flat).
'$lists_flatten'([], Acc, Acc).
'$lists_flatten'([Head | Tail], Acc, Flat) :-
    '$lists_flatten'(Head, Acc, Mid),
    '$lists_flatten'(Tail, Mid, Flat).
'$lists_flatten'(X, Acc, Flat) :- \+ is_list(X), append(Acc, [X], Flat).

%! `max_member(List, Max)`: Max is the largest element of List in the standard order of terms (ProbLog's
%! argument order; SWI-Prolog's is `max_member(Max, List)`).
max_member([X | Xs], Max) :- '$lists_max_member'(Xs, X, Max).
'$lists_max_member'([], Max, Max).
'$lists_max_member'([X | Xs], Best, Max) :- Best @> X, '$lists_max_member'(Xs, Best, Max).
'$lists_max_member'([X | Xs], Best, Max) :- Best @=< X, '$lists_max_member'(Xs, X, Max).

%! `min_member(List, Min)`: Min is the smallest element of List in the standard order of terms (ProbLog's
%! argument order; ProbLog 2.3's own clauses give the largest, docs/notes/problog.md).
min_member([X | Xs], Min) :- '$lists_min_member'(Xs, X, Min).
'$lists_min_member'([], Min, Min).
'$lists_min_member'([X | Xs], Best, Min) :- Best @< X, '$lists_min_member'(Xs, Best, Min).
'$lists_min_member'([X | Xs], Best, Min) :- Best @>= X, '$lists_min_member'(Xs, X, Min).

%! `sumlist(List, Sum)`: the old name of `sum_list/2`.
sumlist(List, Sum) :- sum_list(List, Sum).

%! `numlist(Low, High, List)`: List is [Low, Low + 1, ..., High].
numlist(Low, Low, [Low]).
numlist(Low, High, [Low | Rest]) :- Low < High, Next is Low + 1, numlist(Next, High, Rest).

%! `is_set(List)`: List has no element twice.
is_set(List) :- sort(List, Set), same_length(List, Set).

%! `list_to_set(List, Set)`: Set is List with each element's later repetitions removed.
list_to_set(List, Set) :- '$lists_to_set'(List, [], Set).
'$lists_to_set'([], _, []).
'$lists_to_set'([X | Xs], Seen, Set) :- '$lists_seen'(X, Seen), '$lists_to_set'(Xs, Seen, Set).
'$lists_to_set'([X | Xs], Seen, [X | Set]) :-
    \+ '$lists_seen'(X, Seen),
    '$lists_to_set'(Xs, [X | Seen], Set).
'$lists_seen'(X, Seen) :- member(Y, Seen), Y == X.

%! `intersection(A, B, C)`: C holds the elements of A that are members of B.
intersection([], _, []).
intersection([X | Xs], B, [X | C]) :- memberchk(X, B), intersection(Xs, B, C).
intersection([X | Xs], B, C) :- \+ memberchk(X, B), intersection(Xs, B, C).

%! `union(A, B, C)`: C is B preceded by the elements of A that are not members of B.
union([], B, B).
union([X | Xs], B, C) :- memberchk(X, B), union(Xs, B, C).
union([X | Xs], B, [X | C]) :- \+ memberchk(X, B), union(Xs, B, C).

%! `subset(A, B)`: every element of A is a member of B.
subset([], _).
subset([X | Xs], B) :- memberchk(X, B), subset(Xs, B).

%! `subtract(A, B, C)`: C holds the elements of A that are not members of B.
subtract([], _, []).
subtract([X | Xs], B, C) :- memberchk(X, B), subtract(Xs, B, C).
subtract([X | Xs], B, [X | C]) :- \+ memberchk(X, B), subtract(Xs, B, C).

% library(apply)

%! `maplist(G, L)`: G holds for every element of L.
maplist(_, []).
maplist(G, [X | Xs]) :- call(G, X), maplist(G, Xs).

%! `maplist(G, L1, L2)`: G holds for every pair of elements at the same place of L1 and L2.
maplist(_, [], []).
maplist(G, [X | Xs], [Y | Ys]) :- call(G, X, Y), maplist(G, Xs, Ys).

%! `maplist(G, L1, L2, L3)`: G holds for every triple of elements at the same place.
maplist(_, [], [], []).
maplist(G, [X | Xs], [Y | Ys], [Z | Zs]) :- call(G, X, Y, Z), maplist(G, Xs, Ys, Zs).

%! `maplist(G, L1, L2, L3, L4)`: G holds for every four elements at the same place.
maplist(_, [], [], [], []).
maplist(G, [X | Xs], [Y | Ys], [Z | Zs], [W | Ws]) :-
    call(G, X, Y, Z, W),
    maplist(G, Xs, Ys, Zs, Ws).

%! `include(G, List, Included)`: Included holds the elements of List for which G holds.
include(_, [], []).
include(G, [X | Xs], [X | Ys]) :- call(G, X), include(G, Xs, Ys).
include(G, [X | Xs], Ys) :- \+ call(G, X), include(G, Xs, Ys).

%! `exclude(G, List, Excluded)`: Excluded holds the elements of List for which G does not hold.
exclude(_, [], []).
exclude(G, [X | Xs], [X | Ys]) :- \+ call(G, X), exclude(G, Xs, Ys).
exclude(G, [X | Xs], Ys) :- call(G, X), exclude(G, Xs, Ys).

%! `partition(G, List, In, Out)`: In holds the elements for which G holds, Out the others.
partition(_, [], [], []).
partition(G, [X | Xs], [X | In], Out) :- call(G, X), partition(G, Xs, In, Out).
partition(G, [X | Xs], In, [X | Out]) :- \+ call(G, X), partition(G, Xs, In, Out).

%! `convlist(G, List, Mapped)`: Mapped holds Y for each X of List where G(X, Y) holds.
convlist(_, [], []).
convlist(G, [X | Xs], [Y | Ys]) :- call(G, X, Y), convlist(G, Xs, Ys).
convlist(G, [X | Xs], Ys) :- \+ call(G, X, _), convlist(G, Xs, Ys).

%! `foldl(G, List, V0, V)`: V is V0 folded over List by G(X, Acc, Next).
foldl(_, [], V, V).
foldl(G, [X | Xs], V0, V) :- call(G, X, V0, V1), foldl(G, Xs, V1, V).

%! `foldl(G, L1, L2, V0, V)`: V is V0 folded over the pairs of L1 and L2 by G(X, Y, Acc, Next).
foldl(_, [], [], V, V).
foldl(G, [X | Xs], [Y | Ys], V0, V) :- call(G, X, Y, V0, V1), foldl(G, Xs, Ys, V1, V).

%! `foldl(G, L1, L2, L3, V0, V)`: V is V0 folded over the triples of L1, L2 and L3 by G.
foldl(_, [], [], [], V, V).
foldl(G, [X | Xs], [Y | Ys], [Z | Zs], V0, V) :-
    call(G, X, Y, Z, V0, V1),
    foldl(G, Xs, Ys, Zs, V1, V).
