# fsw_node's process (the flight computer) killed on the parachute, 60 s before the nominal
# lander separation, and started again 2 s later: a processor reset with a warm restart,
# the flight software resuming from the state it keeps every frame in memory that
# survives the reset (fsw_node.node: warm_store). While it is down no command comes and the
# sim holds the last one (no thruster or engine fires under the parachute); the IMU's
# increments of the outage are lost, so the navigation dead-reckons over them and the
# radar, already locked, must pull it back before the separation. The restart of the
# process over DDS adds 2-4 s of wall time, times the rate, to the outage.
# The campaign flies it from a checkpoint taken in process after the radar's lock
# (`checkpoint:`); by hand:
#   edl run --mode inprocess --out C --checkpoint-at radar_lock --no-report
#   edl run --from C/checkpoints/radar_lock --faults nominal_fsw_node_restart \
#       --pacing realtime --out R
name: nominal_fsw_node_restart
description: "fsw_node killed on the parachute 60 s before separation, warm restart 2 s later"
scenario: nominal
checkpoint: radar_lock
faults:
  - name: fsw_kill
    kind: process_kill
    trigger: {time: {value: 915.0, unit: s, source: "E: 60 s before the nominal separation (975.7 s), radar locked"}}
    duration: {value: 2.0, unit: s, source: "E: a processor reset and warm restart"}
    params: {node: fsw_node}
expect:
  - {event: fault_warm_restart, source: fsw, after: fsw_kill, within: {value: 20.0, unit: s, source: "E: the reset plus the process's start over DDS (2-4 s of wall time) at up to x4"}}
  - {no_event: fault_fsw_exception}
  - {event: lander_separation, source: fsw, after: fsw_kill}
  - {figure: separation_agl_m, min: {value: 800.0, unit: m, source: "E: near the 940 m trigger"}, max: {value: 1000.0, unit: m, source: "E: near the 940 m trigger"}}
  - {figure: touchdown_vertical_speed_mps, min: {value: 1.4, unit: m/s, source: "S: sec. VI.C, greater than 1.4 m/s"}, max: {value: 3.0, unit: m/s, source: "S: sec. VI.C, less than 3 m/s"}}
  - {figure: touchdown_horizontal_speed_mps, max: {value: 1.0, unit: m/s, source: "S: sec. VI.C, less than 1 m/s"}}
  - {finish: touchdown}
