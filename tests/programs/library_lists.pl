% library(lists) over probabilistic facts: select/3, selectchk/3, delete/3, last/2, subtract/3,
% intersection/3, union/3, list_to_set/2, permutation/2, flatten/2, nextto/3, numlist/3, max_member/2,
% nth0/4, nth1/4, is_set/1, subset/2, prefix/2, same_length/2. (ProbLog 2.3's min_member/2 and append/2
% give wrong answers, and it misses instances of a non-ground permutation query: those are checked in
% compiler/src/library.rs instead, docs/notes/problog.md.)
:- use_module(library(lists)).
0.6::item(a).
0.3::item(b).
0.8::item(c).
0.5::item(d).
0.4::big(3).
0.7::big(5).
picked(X, Rest) :- select(X, [a, b, c], Rest), item(X).
first_b(Rest) :- selectchk(b, [a, b, c, b], Rest), item(b).
without(R) :- delete([a, b, a, c], a, R), item(a).
last_item(X) :- last([a, b, c, d], X), item(X).
kept(R) :- subtract([a, b, c, d], [b, d], R), item(a).
common(X) :- intersection([a, b, c], [c, a, d], I), member(X, I), item(X).
joined(U) :- union([a, b], [b, c], U), item(b).
unique(S) :- list_to_set([c, a, c, b, a], S), item(c).
perm(P) :- permutation([a, b, c], P), P = [X | _], item(X).
flat(F) :- flatten([a, [b, [c, d]], []], F), item(d).
neighbours(X, Y) :- nextto(X, Y, [a, b, c, d]), item(X), item(Y).
range_big(N) :- numlist(1, 5, L), member(N, L), big(N).
top(M) :- max_member([b, d, a, c], M), item(M).
at0(I, X) :- nth0(I, [a, b, c], X, _), item(X).
at1(R) :- nth1(2, [a, b, c], X, R), item(X).
set_check :- is_set([a, b, c]), \+ is_set([a, b, a]), item(a).
sub :- subset([a, c], [c, b, a]), item(c).
total(S) :- sum_list([1, 2, 3.5], S), big(3).
pre(P) :- prefix(P, [a, b]), item(b).
same :- same_length([a, b], [c, d]), \+ same_length([a], []), item(d).
query(picked(X, R)).
query(first_b(R)).
query(without(R)).
query(last_item(X)).
query(kept(R)).
query(common(X)).
query(joined(U)).
query(unique(S)).
query(perm([a, b, c])).
query(perm([a, c, b])).
query(perm([c, b, a])).
query(perm([b, b, a])).
query(flat(F)).
query(neighbours(X, Y)).
query(range_big(N)).
query(top(M)).
query(at0(I, X)).
query(at1(R)).
query(set_check).
query(sub).
query(total(S)).
query(pre(P)).
query(same).
