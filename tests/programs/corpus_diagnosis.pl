% Medical diagnosis with noisy-OR causes and negated findings (the shape of ProbLog's diagnosis
% examples): diseases cause symptoms independently, a test result is evidence.
0.05::disease(flu). 0.01::disease(covid). 0.1::disease(cold).
0.8::causes(flu, fever). 0.7::causes(covid, fever). 0.1::causes(cold, fever).
0.5::causes(flu, cough). 0.6::causes(covid, cough). 0.8::causes(cold, cough).
0.9::causes(covid, anosmia).
0.02::leak(fever). 0.05::leak(cough).
symptom(S) :- disease(D), causes(D, S).
symptom(S) :- leak(S).
evidence(symptom(fever)).
evidence(symptom(cough)).
evidence(\+ symptom(anosmia)).
query(disease(_)).
