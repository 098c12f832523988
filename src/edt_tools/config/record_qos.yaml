# QoS overrides for `ros2 bag record --qos-profile-overrides-path` of the edt topics under the
# namespace /edt (the compose file's): the recorder subscribes with the nodes' own QoS, keep-all
# and reliable on the per-step topics, so the bag holds every message of every step, and
# transient-local (and keep-all, so that no law is replaced before it is written) on the latched
# current law; keep-all and reliable on the nodes' health (/diagnostics, the transition events).
# transfer.launch.py writes the same for its namespace.
/edt/elements:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/tether_current:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/current_law:
  history: keep_all
  reliability: reliable
  durability: transient_local
/edt/elements_truth:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/libration:
  history: keep_all
  reliability: reliable
  durability: volatile
/diagnostics:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/plant/transition_event:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/guidance/transition_event:
  history: keep_all
  reliability: reliable
  durability: volatile
/edt/current_controller/transition_event:
  history: keep_all
  reliability: reliable
  durability: volatile
