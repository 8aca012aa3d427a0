# Packaged default robot config: the HSABot of Ketchum et al. and Kaarthik et al.
# A user config (--config FILE, or ./hsagait.yaml) overrides any field; mappings merge
# key by key, lists and scalars replace. SI units: metres, radians, seconds; pulses in µs.
format: 1
robot: sim            # which rig to build: sim (MuJoCo HSABot) or hsabot (serial + camera)

body:
  length: 0.15        # m, along body x (1 BL)
  width: 0.13         # m, along body y

# Leg L owns servos 4L..4L+3 (A = 0-3, B = 4-7, C = 8-11, D = 12-15).
legs: [A, B, C, D]

# Seven primitives: neutral, extend, contract and a tilt to each of four sides, as the states
# of a leg's four servos (0 fully left, 0.5 centred, 1 fully right). Neighbouring actuators
# have opposite handedness, so [1, 0, 1, 0] lengthens all four. Which tilt points which way
# depends on how a leg is mounted; per-leg overrides go under leg_primitives.
primitives:
  neutral: [0.5, 0.5, 0.5, 0.5]
  extend: [1.0, 0.0, 1.0, 0.0]
  contract: [0.0, 1.0, 0.0, 1.0]
  tilt_front: [0.0, 1.0, 1.0, 0.0]
  tilt_back: [1.0, 0.0, 0.0, 1.0]
  tilt_left: [0.0, 0.0, 1.0, 1.0]
  tilt_right: [1.0, 1.0, 0.0, 0.0]
leg_primitives: {}    # e.g. {B: {tilt_front: [1, 0, 0, 1], tilt_back: [0, 1, 1, 0]}}

# The robot's mirror images, with which a search turns the gaits beside its output into
# first guesses (docs/search.md, "Hints"): `mirror` reflects the robot across its body x
# axis (left and right swap: A front-left <-> B front-right, D back-left <-> C back-right),
# `rotate` turns it half a turn about the vertical (front and back swap, and left and
# right). Each maps legs and primitives (A: B maps B to A too; those not named map to
# themselves); null leaves one out (a robot that is not symmetric that way). An image a
# user config names replaces this one whole; a user config with other leg or primitive
# names and no images of its own has none.
symmetry:
  mirror:
    legs: {A: B, B: A, C: D, D: C}
    primitives: {tilt_left: tilt_right, tilt_right: tilt_left}
  rotate:
    legs: {A: C, B: D, C: A, D: B}
    primitives: {tilt_left: tilt_right, tilt_right: tilt_left, tilt_front: tilt_back, tilt_back: tilt_front}

# Servo calibration: PCA9685 channel, pulse widths (µs) at states 0 / 0.5 / 1 over the
# nominal travel, and direction (+1, or -1 for a reversed servo). The earlier firmware maps
# 0-180 degrees to 110-550 ticks of 4096 at 50 Hz, i.e. about 537 / 1611 / 2686 µs.
travel_limit: 0.8     # fraction of nominal travel actually used (protects the HSAs)
servo_defaults: {pulse_us: [537, 1611, 2686], direction: 1}
servos: {}            # per-servo overrides keyed by servo index 0-15, e.g. {3: {direction: -1}}

step_delay: 0.1       # s per gait step (the paper's speed runs); 0.25 preserves the legs

serial:
  port: auto          # device path, 'auto' (Teensy by USB vendor id 16C0), or a pyserial URL
  baudrate: 115200
  timeout: 0.2        # s to wait for each reply
  retries: 3
  watchdog: 1.0       # s without a valid frame before the firmware parks the servos
  watchdog_action: neutral   # neutral or relax
  pca9685_oscillator_hz: 25000000

camera:               # the lab's overhead camera (the simulator's is sim.camera)
  device: 0           # index, device path, video file or image folder
  width: 1280         # px: the mode asked of the camera; video and image frames must match
  height: 720
  fps: 15
  max_frame_age: 0.2  # s; older frames are refused
  # This camera's calibrated pinhole intrinsics (px) and OpenCV distortion [k1, k2, p1, p2, k3]:
  # `hsagait calibrate camera` writes all five. Unset (null), the camera is uncalibrated: the
  # tracker refuses it and `hsagait doctor` fails, rather than assume some other lens.
  fx: null
  fy: null
  cx: null
  cy: null
  distortion: null
  # rad (not degrees), each within +-0.35: how far the camera is turned from looking straight
  # down, about its own x axis (image right) then its y axis (image down). Positive tilt[0]
  # shifts the view towards the image's bottom edge (the point straight below the camera
  # shows above the image centre); positive tilt[1] towards its left edge (that point shows
  # right of the centre). `hsagait calibrate tags` measures it in this convention; the
  # tracker takes the table's tilt from here.
  tilt: [0.0, 0.0]

tags:
  family: tag36h11
  origin_id: 0
  origin_size: 0.055  # m, measured at the black border
  robot_id: 1
  robot_size: 0.055
  robot_height: 0.06  # m, robot tag above the table plane
  robot_offset: [0.0, 0.0]   # m, body origin relative to the tag centre, in the tag frame
  decimate: 1.0
  threads: 1
  frames_per_measurement: 1   # frames combined per pose (outliers rejected when >= 3); one
                              # rendered frame is already 0.04 mm RMS, and each extra frame
                              # costs 1/fps of standing still per search evaluation
  lost_tag_timeout: 5.0      # s to wait for a lost tag during a search or trace
  max_blur: 1.1       # px: a frame whose tag edges are blurred more (Gaussian sigma) is refused;
                      # `hsagait calibrate tags` prints the blur measured on your camera
  origin_hold: 2.0    # s: while the origin tag is covered, poses keep using the table frame
                      # averaged before, this long, at half their quality; 0 = never

# The cage, in the table (origin-tag) frame.
workspace:
  # m, cage centre. The origin tag lies on the table just outside the cage's -x wall, so
  # the robot never covers it; the (simulated) camera hangs over the cage centre.
  center: [0.45, 0.0]
  size: 0.75          # m, side of the square cage
  margin: 0.1         # m; a search pauses when the robot comes this close to a wall

search:
  settle_time: 0.0    # s to wait before each pose measurement
  cycles_translation: 3
  cycles_rotation: 1

files:
  history_versions: 20  # previous versions kept per file in its folder's .history/
  gaits_dir: gaits      # your gaits (relative: to the working directory); the shipped
                        #   library (hsagait/data/gaits, read only) fills in what it lacks
  logs_dir: logs        # your search logs (relative: to the working directory)

adapt:                # online gait velocities, learned from every run (docs/adaptation.md)
  half_life: 100      # gait cycles: a sample weighs half after this many more cycles of its gait
  min_cycles: 10      # steady cycles an online estimate needs before commands use it
  drift_sigmas: 3.0   # drift: the online mean this many deviations outside the measured band,
  drift_relative: 0.25  # or the gait's own axis changed by this fraction of its measured value
  drift_context: 0.03   # in use (after other gaits, anywhere on the table) a gait differs from
                        # its clean measurement by about this fraction of its motion: in the band
  damage:               # a gait changed suddenly within one command (damage, not wear):
    sigmas: 4.0         #   its cycles this many combined deviations off the estimate before
    relative: 0.25      #   and by this fraction of its motion (docs/adaptation.md)
    cycles: 4           #   steady cycles the command must have played to judge

trace:
  tolerance: [0.05, 0.05, 0.05]   # m, m, rad: drift that triggers a corrective gait
  check_every: 4                  # gait cycles between drift checks

sim:
  seed: 0
  variation: 0.2      # ± relative spread of per-actuator strength and per-leg stiffness
  wear_rate: 1.0      # 1 = normal (noticeable after 1-2 simulated hours); 0 = no wear
  fast_wear: false    # true multiplies wear by 60 (for tests and demos)
  noise: 1.0          # scale of per-evaluation contact and friction variation
  tether: false       # tether drag that grows toward the cage edge
  realtime: false     # pace the simulation to wall time
  pose: tracker       # tracker (rendered camera + AprilTag tracker, as in the lab) or truth
  camera:             # the simulated overhead camera's own lens and mount (not the lab's)
    width: 1280
    height: 720
    fps: 15
    fx: 1000.0        # px; the tracker reading these frames knows this lens exactly
    fy: 1000.0
    cx: 640.0
    cy: 360.0
    distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
    tilt: [0.0, 0.0]  # rad, the convention of camera.tilt
    mount_height: 1.2 # m, camera above the table, over workspace.center
  servo:
    # datasheet: Power HD 1440A servos, slew- and torque-limited (a DC motor behind its gearbox,
    # driven by the servo's position loop, saturating at the supply voltage); lag: the earlier
    # model, each leg joint a first-order lag behind its target (reproduces earlier figures).
    model: datasheet
    voltage: 4.8            # V (datasheet model): 4.8 to 6.0
    speed_s_per_60deg: null # s per 60° at no load; null: the datasheet's (0.10 at 4.8 V, 0.08 at 6 V)
    stall_torque: null      # N·m; null: the datasheet's (0.069 = 0.7 kg·cm at 4.8 V, 0.078 at 6 V)
    time_constant: 0.02     # s (lag model)
  leg:
    # The datasheet model's HSA leg (docs/simulator.md); `hsagait sim fit TABLE.csv` fits these
    # to a measured sweep and writes them as a config for --config. HSAs 0-3 as a leg's
    # actuators: 0 front-left, 1 front-right, 2 back-right, 3 back-left. The lag model ignores it.
    stroke: 0.007           # m: an HSA's free extension at 72° of twist (state 0.5 -> 1)
    lever: 0.02976190476190476  # m: each HSA's distance from the leg's bending axes (= 0.05 rad
                            # of tilt at full stroke against 10 N·m/rad: the earlier leg, exactly)
    hsa_stiffness: 600.0    # N/m per HSA (four in parallel)
    bending_stiffness: 7.874149659863946  # N·m/rad: the leg's own, beyond its HSAs' (10 - 4kℓ²)
    strength: [1.0, 1.0, 1.0, 1.0]  # each HSA's stroke relative to `stroke`
    contraction: null       # m below neutral each HSA can shorten, 4 values; null: no stop
  faults: []                # a damaged robot (docs/simulator.md, Faults), e.g.
                            # [{kind: dead, servo: A1}, {kind: weak, leg: B, strength: 0.4}]
