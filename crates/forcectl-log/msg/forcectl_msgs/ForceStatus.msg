# The part of a forcectl force sample that geometry_msgs/WrenchStamped does not
# carry. Logged right after the /force/measured and /force/reference wrenches
# of the same sample, with the same stamp.

# Frame of the force task: the tool frame.
std_msgs/Header header

# How many components of the /force/measured (/force/reference) wrench the
# force task has, 0 to 6, counted in the order Fx Fy Fz Mx My Mz; the
# components past them are written as 0 and are not part of the task.
uint8 measured_axes
uint8 reference_axes

# Force after conditioning (offset, gravity compensation, filtering) as the
# force law sees it, per axis of the force task, N (forces) and N m (torques).
float64[] conditioned

# True while the force sensor reports a fault or implausible data.
bool sensor_fault
