% ProbLog tutorial: tossing two biased coins, the probability that some toss shows heads.
0.5::heads1.
0.6::heads2.
someHeads :- heads1.
someHeads :- heads2.
twoHeads :- heads1, heads2.
query(someHeads).
query(twoHeads).
