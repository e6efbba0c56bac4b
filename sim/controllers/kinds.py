"""Controller kinds understood by the compiled kernels (sim.kernel._control, sim.drop_kernel._control)."""

CONSTANT = 0
PID_HEAVISIDE = 1
FUZZY = 2
SKYHOOK_ON_OFF = 3
SKYHOOK_CONTINUOUS = 4
GROUNDHOOK = 5
HYBRID = 6
LQR_CLIPPED = 7
FORCE_TRACKING = 8  # touchdown only (sim.drop_kernel._control)


def param_length(kind: int, n: int, nf: int, ng: int) -> int:
    """How many kernel parameters a law of ``kind`` takes on a model of n coordinates,
    nf force elements and ng runway inputs (layouts: sim.kernel._control)."""
    return {
        CONSTANT: nf,
        PID_HEAVISIDE: 4 * nf + 1,
        FUZZY: 2,
        SKYHOOK_ON_OFF: nf,
        SKYHOOK_CONTINUOUS: 2 * nf,
        GROUNDHOOK: nf,
        HYBRID: 1 + 2 * nf,
        LQR_CLIPPED: nf + nf * 2 * n + n * ng,
        FORCE_TRACKING: 2 * nf + 2,
    }[kind]
