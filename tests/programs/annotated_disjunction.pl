% Ground annotated disjunctions, one summing to 1 and one leaving probability to "none of them".
0.2::red; 0.3::green; 0.5::blue.
0.1::small; 0.4::large.
colourful :- red ; green.
red_or_large :- red ; large.
neither :- \+ small, \+ large.
query(red).
query(green).
query(blue).
query(colourful).
query(red_or_large).
query(neither).
