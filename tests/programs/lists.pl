% Lists: member/2, append/3, length/2 over ground lists with probabilistic items.
:- use_module(library(lists)).
0.6::item(a).
0.3::item(b).
0.8::item(c).
0.5::item(d).
basket([a, b, c, d]).
chosen(X) :- basket(L), member(X, L), item(X).
split_ok :- append(Front, [c | _], [a, b, c, d]), length(Front, 2), item(c).
prefix_items :- append([X, Y], _, [a, b, c, d]), item(X), item(Y).
long_basket :- basket(L), length(L, N), N > 3, item(d).
last_two(X, Y) :- append(_, [X, Y], [a, b, c, d]), item(X), item(Y).
query(chosen(X)).
query(split_ok).
query(prefix_items).
query(long_basket).
query(last_two(X, Y)).
