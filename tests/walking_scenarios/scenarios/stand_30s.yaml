# Standing still for 30 s under the walking controller (estimator, DCM stabilizer, ankle
# admittance, gravity feed-forward): the CoM must not drift. 33 s: the test measures the drift over
# the 30 s that follow the 3 s start-up blend.
duration_s: 33.0
seed: 11
start: standing
