# Standing still for 30 s under the walking controller (estimator, DCM stabilizer, ankle
# admittance, gravity feed-forward): the CoM must not drift.
duration_s: 30.0
seed: 11
start: standing
