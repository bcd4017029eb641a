# One joint controller's state (control_msgs/JointControllerState): the desired value, the
# measured value and its rate, their difference, the update period, the output and the PID
# gains in use.
Header header
float64 set_point
float64 process_value
float64 process_value_dot
float64 error
float64 time_step
float64 command
float64 p
float64 i
float64 d
float64 i_clamp
bool antiwindup
