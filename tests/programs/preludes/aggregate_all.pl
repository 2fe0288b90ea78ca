% ProbLog 2.3 has no aggregate_all/3. bench/problog_reference.py prepends this file to a program whose header
% names it (`% problog-prelude: aggregate_all.pl`), so that ProbLog computes the answers of SWI-Prolog's
% aggregate_all/3 written over its own findall/3: the meaning CoCo gives it (docs/notes/problog.md).
:- use_module(library(lists)).
aggregate_all(count, G, N) :- findall(x, G, L), length(L, N).
aggregate_all(count(T), G, N) :- findall(T, G, L), length(L, N).
aggregate_all(sum(E), G, S) :- findall(E, G, L), sum_list(L, S).
aggregate_all(max(E), G, M) :- findall(E, G, L), max_list(L, M).
aggregate_all(min(E), G, M) :- findall(E, G, L), min_list(L, M).
aggregate_all(bag(E), G, L) :- findall(E, G, L).
aggregate_all(set(E), G, S) :- findall(E, G, L), sort(L, S).
