"""The generic POMDP toolkit: knows nothing of gridworlds or of ATE-POMDPs.

`model` (the tabular POMDP), `examples` (classic problems), `protocols` (what a policy
and an updater are), `belief` (the Bayes filter), `policy` (value functions and
controllers), `stepthrough` (Algorithm 5: a policy stepped through a model),
`evaluation` (returns of a policy, simulated or exact), `belief_space` (samples of
beliefs, node beliefs), `pictures` (drawings of solutions) and `spec` (a keyword model
builder).
"""
