# Phoenix flight software (fsw_node, mode "edl"): navigation, EDL sequencer, fault limits.
# Everything the FSW knows comes from this file, the files it names and its sensors; it
# never reads the truth side's files. Where a value equals a design value the truth is
# built from, it is the FSW's own copy ("FSW model"), so the truth can be dispersed away.
#
# Frames: MCI (Mars-centred inertial, z = spin axis, x toward the prime meridian at t = 0);
# body = capsule/lander structural frame (+x forward along the axis: toward the ground
# under the parachute); sensor mounts as roll-pitch-yaw (z-y-x) of the sensor axes in the
# body frame and positions in the structural frame [m]; local ENU at the vehicle.
mode: edl
uplink_file: phoenix_uplink.yaml  # onboard state at E-10 min (scripts/make_uplink.py)
control_file: phoenix_control.yaml  # fsw_node.control.load_control

planet:
  gm: {value: 4.2828372e13, unit: "m^3/s^2", source: "F: JPL planetary constants (phoenix-data.md); FSW gravity model"}
  equatorial_radius: {value: 3396190.0, unit: m, source: "F: IAU/MOLA equatorial radius (phoenix-data.md); J2 reference radius and datum ellipsoid"}
  polar_radius: {value: 3376200.0, unit: m, source: "F: IAU/MOLA polar radius (phoenix-data.md); datum ellipsoid"}
  j2: {value: 1.96045e-3, unit: "-", source: "F: Mars J2 (phoenix-data.md); FSW gravity model"}
  rotation_rate: {value: 7.088218e-5, unit: rad/s, source: "F: JPL Horizons (phoenix-data.md)"}

ground:
  # Onboard ground model: a sphere through the landing site, at its a-priori elevation
  # below the datum ellipsoid (the altitude reference of the a-priori atmosphere too).
  site_latitude: {value: 68.2, unit: deg, source: "F: Phoenix landing site 68.2 N (Withers & Catling 2009), geocentric"}
  site_elevation: {value: -4100.0, unit: m, source: "F: MOLA elevation -4.1 km of the landing site (Withers & Catling 2009), known a priori"}

imu:
  position: {value: [-0.60, 0.0, 0.0], unit: m, source: "E: FSW model of the IMU mount (structural frame)"}
  orientation_rpy: {value: [0.0, 0.0, 0.0], unit: deg, source: "E: FSW model: IMU axes aligned with the structural frame"}
  max_specific_force: {value: 20.0, unit: g, source: "E: plausibility limit, over twice the flight peak deceleration (F: 82.96 m/s^2, Phoenix SPICE via kwan3217/idl phx_edl.pro, phoenix-data.md)"}
  max_rate: {value: 200.0, unit: deg/s, source: "E: plausibility limit; EDL rates stay below the radar's 100 deg/s (S: sec. I)"}
  cycle: {value: 0.05, unit: s, source: "E: 20 Hz flight-software cycle (one IMU interval)"}
  cycle_tolerance: {value: 0.001, unit: s, source: "E: timing jitter tolerated before an interval is called a gap"}

radar:
  mount_position: {value: [-0.40, 0.0, 0.0], unit: m, source: "E: FSW model of the antenna mount (structural frame)"}
  mount_rpy: {value: [0.0, 0.0, 0.0], unit: deg, source: "E: FSW model: antenna axes aligned with the structural frame"}
  max_altitude: {value: 10000.0, unit: m, source: "E: plausibility limit, above any altitude the radar can lock at"}
  max_speed: {value: 300.0, unit: m/s, source: "E: plausibility limit, above any speed on the parachute"}
  altitude_sigma_floor: {value: 0.5, unit: m, source: "E: least altitude 1-sigma the filter trusts"}
  velocity_sigma_floor: {value: 0.1, unit: m/s, source: "E: least velocity 1-sigma the filter trusts"}

navigation:
  # Error-state Kalman filter (9 states: position, velocity, attitude errors in MCI).
  initial_position_sigma: {value: 1000.0, unit: m, source: "E: per-axis knowledge of the uplinked E-10 min position"}
  initial_velocity_sigma: {value: 0.5, unit: m/s, source: "E: per-axis knowledge of the uplinked velocity"}
  initial_attitude_sigma: {value: 0.1, unit: deg, source: "E: per-axis knowledge of the uplinked attitude"}
  accel_noise_density: {value: 0.003, unit: "m/s^2/sqrt(Hz)", source: "E: accelerometer noise plus unmodelled specific force (sculling, lever arm), white"}
  gyro_noise_density: {value: 0.01, unit: "deg/sqrt(h)", source: "E: gyro angle random walk with margin"}
  attitude_velocity_sigma: {value: 0.2, unit: deg, source: "E: attitude error used to de-weight radar velocity rotated to MCI"}
  gate_sigma: {value: 5.0, unit: "-", source: "E: innovation gate, in sigmas of the innovation"}
  # Radar qualification before the first radar altitude is used: that many consecutive valid
  # altitudes must fall at the navigated vertical speed (a lock on the falling heatshield
  # while the ground is out of range holds its range; fsw_node/navigation.py). The slope of
  # 10 altitudes over 0.45 s with 3 m noise is good to ~6 m/s (1 sigma); the IMU-only
  # vertical speed to ~5 m/s at radar power-on (Monte Carlo cases).
  radar_qualify_cycles: 10  # cycles (0.5 s)
  radar_qualify_rate_tolerance: {value: 20.0, unit: m/s, source: "E: 3 sigma of the slope's noise and the navigated vertical speed's error, well below the ~60 m/s a heatshield lock misses by"}
  max_rejections: 40  # consecutive rejected radar cycles (2 s) before the filter reopens
  reopen_position_sigma: {value: 2000.0, unit: m, source: "E: position sigma the filter reopens with after persistent rejections"}
  reopen_velocity_sigma: {value: 10.0, unit: m/s, source: "E: velocity sigma the filter reopens with"}
  # Dead reckoning over a gap in the IMU data (an outage, a warm restart of the flight
  # computer): the last specific force is held, the last rate only for the first
  # dead_reckon_rate_span of the gap (under the parachute the capsule rocks on its bridles
  # and the riser: an old rate extrapolated for seconds turns the attitude far off, the mean
  # rate is near zero), and the covariance grows as for an unknown constant error of the
  # held values (fsw_node/navigation.py: dead_reckon).
  dead_reckon_accel_sigma: {value: 1.0, unit: m/s^2, source: "E: change of the specific force over a gap of seconds on the parachute (swing, drag), 1 sigma per axis"}
  dead_reckon_rate_sigma: {value: 5.0, unit: deg/s, source: "E: rocking rates of the capsule on the parachute in descent (a few deg/s), 1 sigma per axis"}
  dead_reckon_rate_span: {value: 0.25, unit: s, source: "E: five cycles: a short dropout keeps the last rate, a long gap holds the attitude"}

mass:
  entry_mass: {value: 572.743, unit: kg, source: "F: entry mass (kwan3217/idl phoenix_mass_prop.pro); FSW model"}
  heatshield_mass: {value: 72.0, unit: kg, source: "E: FSW model of the heatshield mass"}
  lander_mass: {value: 420.0, unit: kg, source: "E: FSW model of the lander at separation (350 kg dry F + hydrazine)"}
  engine_thrust: {value: 293.0, unit: N, source: "E: FSW model (F: MR-107N class, about 293 N)"}
  engine_isp: {value: 230.0, unit: s, source: "E: FSW model of the hydrazine engines' specific impulse"}
  standard_gravity: {value: 9.80665, unit: "m/s^2", source: "F: CGPM standard gravity (definition of Isp and g)"}

sequence:
  entry:
    sensed_acceleration: {value: 0.5, unit: "m/s^2", source: "E: about 0.05 g of sensed drag marks the sensible atmosphere"}
    persistence: 5  # cycles (0.25 s): one noisy sample cannot declare entry
    backup_time: {value: 720.0, unit: s, source: "E: predicted entry interface (600 s after the uplink) + 120 s, past the predicted peak deceleration; leaves the mortar window (60 s arm delay) open before the nominal deploy near E+227 s"}
  mortar_fire:
    # Onboard criterion: navigated planet-relative speed <= mach x a-priori speed of sound at
    # the navigated altitude (a velocity trigger of ~370 m/s, as Phoenix's navigated-velocity
    # trigger; see fsw_node/sequencer.py for why).
    mach: {value: 1.65, unit: "-", source: "S: parachute deployed when slowed to Mach 1.65 (sec. II)"}
    speed_of_sound:
      # a = sqrt(gamma R T): gamma 1.29, R 192.1 J/(kg K), T of the a-priori atmosphere.
      columns: [altitude, speed_of_sound]
      units: [m, m/s]
      source: "F: T from Mars-GRAM 2010 average profile (AMAT mars-gram-avg.dat via phoenix-data.md), held below 0 km; the FSW's a-priori atmosphere"
      rows: [[-5000.0, 237.4], [0.0, 237.4], [5000.0, 228.6], [10000.0, 221.6], [15000.0, 215.3], [20000.0, 209.2], [25000.0, 203.0], [30000.0, 195.5], [40000.0, 184.7]]
    arm_delay: {value: 60.0, unit: s, source: "E: after entry detection (nominally E+51 s); the capsule is far above Mach 1.65 that early"}
    persistence: 3  # cycles
    backup_time: {value: 240.0, unit: s, source: "E: after entry detection; nominal deploy about 175 s after it"}
  heatshield_jettison:
    delay: {value: 15.0, unit: s, source: "S: sec. II / F: NASA EDL schedule, 15 s after parachute deploy"}
  leg_deploy:
    delay: {value: 10.0, unit: s, source: "F: NASA EDL schedule, legs 10 s after the heatshield"}
  radar_on:
    delay: {value: 50.0, unit: s, source: "F: NASA EDL schedule, radar on E+297 s, 50 s after the legs"}
  radar_lock:
    persistence: 10  # cycles (0.5 s) of accepted radar altitude
  lander_separation:
    altitude: {value: 940.0, unit: m, source: "S: nominal lander separation at 940 m, chosen by the FSW from the radar"}
    persistence: 3  # cycles of a valid, accepted radar altitude at or below it
    # backup: if the radar never locked, navigated (IMU-only) altitude at or below it
  engine_start:
    delay: {value: 0.5, unit: s, source: "F: about 0.5 s of free fall after separation (NASA captions)"}
  constant_velocity:
    altitude: {value: 45.0, unit: m, source: "F: constant-velocity phase near 40-50 m (telemetry calls); same gate as phoenix_control.yaml"}
    persistence: 2  # cycles
  touchdown:
    gate_altitude: {value: 10.0, unit: m, source: "E: leg switches are read only below this navigated height (F: MPL lesson, New Scientist 2000)"}
    persistence: 1  # cycles: the run ends one cycle after ground contact; the gate does the filtering
    min_legs: 1  # switches that must be closed

faults:
  repeat_cycles: 20  # a persisting fault is reported again every 20 cycles (1 s)
