% Probabilities written as fractions and arithmetic expressions.
1/10::a.
0.5*0.4::b.
1-0.3::c.
(1+1)/8::d.
0.1+0.05::e(1); 2/5::e(2).
any :- a ; b ; c ; d.
query(a).
query(b).
query(c).
query(d).
query(e(X)).
query(any).
