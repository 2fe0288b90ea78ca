% A probabilistic context-free grammar over lists (ProbLog's tutorial on stochastic grammars): the
% probability that a sentence is derived, and which rule started it.
0.5::np([the, dog | T], T); 0.3::np([the, cat | T], T); 0.2::np([a, bird | T], T).
0.7::vp([barks | T], T); 0.3::vp([sees | T0], T) :- np(T0, T).
sentence(L) :- np(L, T), vp(T, []).
query(sentence([the, dog, barks])).
query(sentence([the, cat, sees, a, bird])).
query(sentence([the, dog, sees, the, dog])).
