"""Monte Carlo campaigns: one run, the results store, the ``edt campaign`` command."""
