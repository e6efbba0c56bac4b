"""Controller kinds understood by the compiled kernel (sim.kernel._control)."""

CONSTANT = 0
PID_HEAVISIDE = 1
FUZZY = 2
SKYHOOK_ON_OFF = 3
SKYHOOK_CONTINUOUS = 4
GROUNDHOOK = 5
HYBRID = 6
LQR_CLIPPED = 7
