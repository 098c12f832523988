# Tether current commanded for one control period (positive: away from the Earth, Eq. 2).
std_msgs/Header header          # stamp: simulation time of the period start it applies to [sim time]
uint64 step                     # [-] control step this command answers
float64 current_a               # [A] commanded current, within the limit
float64 unclipped_current_a     # [A] value of the law before clipping
bool saturated                  # [-] true if the limit clipped the law
bool law_active                 # [-] false: no valid law, 0 A commanded
uint32 segment_index            # [-] segment of the law that produced it
# Circuit at the period start (edt_core.physics.tether_circuit; positive current away from the Earth):
float64 emf_v                   # [V] motional EMF L (v_rel x B) . e_r; > 0 drives a positive current
float64 supply_voltage_v        # [V] I R - V_emf: applied by the power system in the direction of I
float64 power_w                 # [W] supply power I (I R - V_emf); > 0 delivered, < 0 harvested
float64 power_limit_w           # [W] peak supply-power limit enforced; 0: none
string limit_bound              # [-] none | current | power: the limit that set current_a
