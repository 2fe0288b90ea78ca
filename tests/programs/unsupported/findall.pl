% findall/3 collects solutions as a list: outside the supported fragment.
0.5::item(a).
0.5::item(b).
items(L) :- findall(X, item(X), L). % error[E0103]
any :- item(_).
query(items(_)).
query(any).
