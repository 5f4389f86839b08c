# radar_node's process is killed 24.45 s before the nominal separation and started again
# 5 s later (a radar box rebooting; on the bench in real time: `edl run --faults
# drop_radar_node_restart --pacing realtime`). fsw_node runs on its own clock and flies
# on without radar outputs; the restarted radar comes up fresh from its parameters (its
# start-up over DDS adds 2-4 s of wall time to the outage, times the rate in sim time)
# and must be measuring again before the separation altitude, so the separation stays at
# a valid radar altitude at or below 940 m.
name: drop_radar_node_restart
description: "radar_node killed for 5 s (plus its restart) 24 s before the separation"
scenario: drop
faults:
  - name: radar_kill
    kind: process_kill
    trigger: {time: {value: 40.0, unit: s, source: "E: 24.45 s before the nominal separation (64.45 s)"}}
    duration: {value: 5.0, unit: s, source: "E: a radar box reboot"}
    params: {node: radar_node}
expect:
  - {event: fault_radar_missing, source: fsw, after: radar_kill, within: {value: 1.0, unit: s, source: "E: within a second of the kill"}}
  - {no_event: fault_fsw_exception}
  - {event: lander_separation, source: fsw, after: radar_kill}
  - {figure: separation_radar_altitude_m, max: {value: 940.0, unit: m, source: "S: separation at a radar altitude at or below 940 m"}}
  - {finish: touchdown}
