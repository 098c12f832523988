"""The paper's scheme: the averaged matrix (Eq. 14), the planner (Eqs. 14-16), the dipole averages
and the clipped law, the precise segments and the segment schedule (Fig. 2)."""
