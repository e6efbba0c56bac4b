"""Controller kinds understood by the compiled kernel (sim.kernel._control)."""

CONSTANT = 0
PID_HEAVISIDE = 1
FUZZY = 2
SKYHOOK = 3  # reserved for semi-active laws beyond the paper
