"""Per-step views of a bag's messages: a step the plant re-published (its command timeout: a stalled
process) repeats its messages, and the first of them is the step's own (the repeats carry the 0 A
the plant holds while it waits)."""

import numpy as np


def first_of_each_step(steps: np.ndarray) -> np.ndarray:
    """Indices of each step's first message, in step order."""
    return np.unique(steps, return_index=True)[1]
