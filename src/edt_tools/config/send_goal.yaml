# Parameters of the goal sender (ros2 run edt_tools send_goal): sends the Transfer goal of a
# scenario (its target or change, guidance.segments and vehicle.current_limit_A) and exits with
# the result code. The key "/**/send_goal" applies under any namespace.
/**/send_goal:
  ros__parameters:
    scenario: orbit_raising          # shipped scenario whose goal is sent
    scenario_file: ""                # a scenario YAML file instead (wins when set)
    segments: 0                      # [-] guidance segments N; 0: the scenario's (5 for orbit_raising)
    control_period_s: 0.0            # [s] 0: the plant's control period
    server_timeout_s: 120.0          # [s] wall time to wait for the guidance's action server
    plant_wait_s: 60.0               # [s] keep re-sending while the guidance has no elements yet
    timeout_s: 0.0                   # [s] wall-time limit of the flight; 0: none
