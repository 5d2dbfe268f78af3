# State of forcectl's outer force loop and its stiffness adaptation, per axis
# of the force task (the axes of the /force/measured wrench, in their order).

# Frame of the force task: the tool frame.
std_msgs/Header header

# Force-law output per axis: a position correction in m (rad for joint axes)
# for a position inner loop, a velocity in m/s (rad/s) for a velocity inner loop.
float64[] u

# Force error e = f_ref - f per axis, N (N m).
float64[] force_error

# Estimated stiffness of sensor and environment K_se per axis, N/m (N m/rad).
float64[] k_se

# Covariance of the K_se estimate per axis (diagonal of the RLS covariance), (N/m)^2.
float64[] k_se_cov

# Force gain K_f per axis, in the force law's units (m/N for a position inner loop).
float64[] k_f

# Forgetting factor lambda of the RLS estimator, dimensionless, 0 < lambda <= 1.
float64 lambda

# True while the stiffness estimator updates its estimate (it freezes out of contact).
bool estimator_updating

# True while a guard limit (speed, deviation, force stop) is tripped.
bool guard_fault

# True while the controller treats the force sensor as faulty.
bool sensor_fault
