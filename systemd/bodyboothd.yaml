# bodyboothd configuration (/etc/bodybooth/bodyboothd.yaml). Every key is optional unless
# marked; unknown keys are an error. Reload with `systemctl reload bodyboothd` (SIGHUP): a
# file that does not validate is reported and the running configuration kept.

# Names this booth in its scan packages and in the host's logs.
appliance_id: booth-1

# The calibration of this booth's cameras, as `bodybooth-host calibrate` printed it
# ("calibration_id: sha256:…"). Each scan carries it (and the digest of this file); the host
# flags a scan made with another calibration than its own. Set it again after every
# calibration: `bodybooth-host booth booth-1 set calibration_id sha256:…`.
calibration_id: ""

# Where finished scan packages wait for the uplink (required). Each scan is written to
# .incoming-<id> and renamed into place when complete, so a reader never sees half a scan.
spool_dir: /var/spool/bodybooth

# The host's certificate (public): each finished scan is sealed to it (CMS, AES-256-GCM) as
# <spool_dir>/<id>.sealed and its plain files removed, so that a stolen booth reveals no one:
# only the host, with its private key, opens a scan. Set it with the uplink below (a booth
# in service should); unset, scans are spooled in the clear (a bench booth, or one whose
# failed scans are looked into on the booth itself).
# seal_to: /etc/bodybooth/pki/host-1.crt

cameras:
  # libcamera: the booth's two cameras. replay: frames from a capture directory (laid out
  # like tests/data/booth-s1), for demonstrations and tests.
  backend: replay
  replay_dir: /usr/share/bodybooth/sample
  front: ""                 # libcamera: the front camera's id ("" = the first in id order)
  side: ""                  # the side camera's ("" = the second)
  width: 1920               # capture size: exactly this, the size the cameras are calibrated
  height: 1080              # at (a camera that would deliver another size is refused)
  buffers: 4                # requests queued per camera (drivers stream only with 2 or more)
  lock_exposure: true       # refuse a camera that cannot fix its exposure (the plate and the
                            # scan must share one); false: let it run on auto exposure

gpio:
  # libgpiod: the booth's lines. script: button presses at fixed times after start
  # (presses_ms), for demonstrations and tests.
  backend: script
  presses_ms: [1000]
  chip: ""                  # "" = find the lines by name on any chip; or gpiochip0 for offsets
  button: button            # a line name, or its offset on `chip`; to ground, pull-up requested
  trigger_front: cam0-trigger
  trigger_side: cam1-trigger  # on the trigger_front's chip: both switch in one request
  led_ready: ""             # "" = no such LED
  led_busy: ""
  led_error: ""
  button_active_low: true   # pressed = the line at ground
  debounce_ms: 20

scan:
  countdown_ms: 3000        # after each prompt, before the trigger; a long press cancels
  long_press_ms: 1500       # a press held this long cancels the scan
  capture_timeout_ms: 2000  # for the frames of one trigger
  trigger_pulse_us: 1000    # width of the camera trigger pulse
  max_skew_ms: 5            # front/side sensor timestamps of the T-pose
  max_retries: 2            # re-prompts of a step whose capture or pose check failed
  idle_refresh_ms: 30000    # background plates are refreshed this often while idle

# On-device vision: the thesis's thresholds (§3.2.1, §4, §5). The host can change any of these
# while the booth runs: `bodybooth-host booth booth-1 set segmentation.chroma_threshold 9`.
segmentation:
  prefilter_px: 3           # box filter on frame and plate before the distortions (odd; 1 = off)
  alpha_low: 0.5            # brightness distortion α below this: subject (darker than a shadow)
  alpha_high: 1.5           # α above this: subject (brighter than a highlight)
  chroma_threshold: 8.0     # chromaticity distortion above this: subject
  booth_shadow: true        # discount the curtain's shadows
  coverage: 0.5             # boundary pixels: subject when their coverage by the mix reaches this
  shade_allowance: 2.0      # the mix may shade the subject's edge by this many DN per DN of residual (0 = linear mix)
  contact_shadow_height: 0.08  # at the feet (this fraction of the body's height; 0 = off), a
  contact_shadow_margin: 8.0   # boundary pixel a darkened floor explains by this much (DN) is floor
  refine_passes: 1          # boundary refinement passes after the finger gaps are opened
  gap_coverage: 0.3         # a pixel this little of its most distinct neighbour (0 = off) is a gap…
  gap_contrast: 40.0        # …between fingers when that neighbour differs from the plate by this (DN)
  light_compensate: true    # take the light's drift since the plate out of each shot (per colour gain)
  light_tolerance: 0.06     # the curtain and floor agree with the gains within this (relative)…
  light_max_change: 0.25    # …and a gain beyond this change, or fewer than this fraction of the
  light_min_agreement: 0.5  # booth agreeing, is a changed booth: "retake the empty-booth image"
silhouette:
  open_px: 3                # opening, then closing, square elements (odd; 1 = off)
  close_px: 3
  min_area_fraction: 0.01   # a smaller largest region is "no subject"…
  max_area_fraction: 0.5    # …and so is a larger one (the light or the camera changed)…
  min_height_fraction: 0.25 # …and one shorter than this fraction of the image height
  cut_row: ~                # a fixed cut line (px); ~ = the top of the leg gap, per person…
  cut_fraction_without_gap: 0.52  # …or, with no gap (legs together, a skirt), this far up the body
  max_off_spot: 0.1         # pose check: the legs this far (fraction of the body's height) off the spot (0 = off)
joints:
  contour_t_arm: 0.035      # boundary corners: T_arm, T_d as fractions of the body height…
  contour_t_d: 0.008
  contour_t_angle_deg: 160  # …and T_angle
  contour_smoothing_px: 1.0 # the contour smoothed first (Gaussian σ, px): the pixel staircase out
  skeleton_t_arm: 0.03      # arm skeleton corners, the same
  skeleton_t_d: 0.01
  skeleton_t_angle_deg: 165
  max_arm_tilt_deg: 25      # pose checks: T-pose upper arms within this of horizontal…
  min_elbow_flexion_deg: 30 # …and the joint view's elbows bent at least this much
legs:                       # the lower body; every figure a fraction of the body's height
  hip_from_top: 0.47        # hip joints this far below the head top (Drillis & Contini: 0.530 up)
  knee_ratio: 0.499         # the knee this far from the hip towards the ankle
  ankle_from: 0.04          # the ankle: the shank's narrowest row this far…
  ankle_to: 0.1             # …to this far above the floor
  axis_margin: 0.03         # the thigh's axis fitted clear of the crotch and the knee by this
  min_crotch_height: 0.38   # a leg gap starting lower is no crotch (thighs touch, or a skirt)
  sole_band: 0.012          # side view: heel and toe taken this close to the floor
keep_colour: true           # ship colour images for texture mapping (false: silhouettes only)

# The link to the host server (TLS with certificates from `bodybooth-certs`). Without this
# section scans stay in the spool. The booth's certificate must name appliance_id.
# uplink:
#   host: bodybooth-host.local   # name or address of the host server
#   port: 7410
#   ca: /etc/bodybooth/pki/ca.crt
#   cert: /etc/bodybooth/pki/booth-1.crt
#   key: /etc/bodybooth/pki/booth-1.key
#   heartbeat_ms: 5000           # the host drops a booth silent for its idle_timeout_ms
#   idle_timeout_ms: 15000       # a host silent this long: reconnect
#   ack_timeout_ms: 60000        # a scan unacknowledged this long: reconnect and resend
#   backoff_min_ms: 250          # reconnects back off from this…
#   backoff_max_ms: 30000        # …doubling up to this
#   drain_ms: 30000              # with exit_after_scans: wait this long for delivery

# A shell command per step to prompt the subject (audio, a display); "" = LEDs only. It finds
# the step in $BODYBOOTH_PROMPT_STEP and, when the step is taken again, what went wrong in
# $BODYBOOTH_PROMPT_REASON (e.g. "the left upper arm is 31° below horizontal (stretch both arms
# out horizontally)"; empty the first time).
prompts:
  tpose: ""
  joint: ""
  arms_side: ""

# The subject's screen: a page served on the board's loopback only (http://127.0.0.1:7080/)
# that shows the person in the booth each pose (drawn), the countdown, why a pose is taken
# again, and how the scan went; systemd/bodybooth-screen.service shows it full-screen on the
# booth's display. Remove the section on a booth without a display.
screen:
  listen: 127.0.0.1
  port: 7080

# 0 = serve until stopped. A positive count stops after that many scans (demos, tests).
exit_after_scans: 0
