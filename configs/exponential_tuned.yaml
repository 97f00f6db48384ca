# exponential_tuned: written by train/tune_exponential.py (grid search)
arm_angle_deg: 0.0
phi0: 1.1825439654021774
lam: 12.0
mean_return: -9.020645384116023
median_peak_N: 5639.288049876826
paper_mean_return: -15.147096824731102
paper_median_peak_N: 5606.985365132021
n_training_scenarios: 48
