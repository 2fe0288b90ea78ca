% `subquery/3` with evidence that no world satisfies (issue 12): ProbLog stops with
% InconsistentEvidenceError, CoCo with E0403.
0.3::a.
never :- fail.
p(P) :- subquery(a, P, [never]).
query(p(P)).
