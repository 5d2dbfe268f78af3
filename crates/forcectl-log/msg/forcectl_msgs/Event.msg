# Something that happened at one instant of a forcectl run.

# The stamp is the instant; the frame id is empty.
std_msgs/Header header

# The task entered the phase named in text.
uint8 PHASE=0
# A fault was raised; text says which.
uint8 FAULT=1
# Anything else worth a line in the log.
uint8 MESSAGE=2

# PHASE, FAULT or MESSAGE.
uint8 kind

# The phase name (approach, contact, impact, tracking, depart, ...), or the
# fault or message text.
string text
