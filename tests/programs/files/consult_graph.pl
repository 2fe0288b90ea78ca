% Consulted by ../consult.pl: a probabilistic graph, and the weights from its neighbour file.
:- consult(consult_weights).
0.6::edge(a, b).
0.7::edge(b, c).
0.5::edge(a, c).
0.8::edge(c, d).
