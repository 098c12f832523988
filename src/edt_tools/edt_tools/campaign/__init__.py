"""Monte Carlo campaigns: one dispersed run flown in-process as a result row, the resumable results store."""
