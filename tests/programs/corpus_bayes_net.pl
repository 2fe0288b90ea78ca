% Corpus (ProbLog tutorial shape): a Bayesian network with probabilistic rules and evidence.
0.3::rain.
0.2::sprinkler :- rain.
0.6::sprinkler :- \+ rain.
0.9::wet :- rain, sprinkler.
0.8::wet :- rain, \+ sprinkler.
0.7::wet :- \+ rain, sprinkler.
0.95::slippery :- wet.
evidence(slippery).
query(rain).
query(sprinkler).
query(wet).
