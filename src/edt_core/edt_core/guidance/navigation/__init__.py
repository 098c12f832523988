"""Navigation: the estimate of the mean elements from the fixes, the orbit fit, and the closed-loop
terminal phase that judges the estimate."""
