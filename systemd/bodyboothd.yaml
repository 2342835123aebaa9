# bodyboothd configuration (/etc/bodybooth/bodyboothd.yaml). Every key is optional unless
# marked; unknown keys are an error. Reload with `systemctl reload bodyboothd` (SIGHUP): a
# file that does not validate is reported and the running configuration kept.

# Names this booth in its scan packages and in the host's logs.
appliance_id: booth-1

# Where finished scan packages wait for the uplink (required). Each scan is written to
# .incoming-<id> and renamed into place when complete, so a reader never sees half a scan.
spool_dir: /var/spool/bodybooth

cameras:
  # replay: frames from a capture directory (laid out like tests/data/booth-s1), for
  # demonstrations and tests. (libcamera: not in this build yet.)
  backend: replay
  replay_dir: /usr/share/bodybooth/sample

gpio:
  # script: button presses at fixed times after start, for demonstrations and tests.
  # (libgpiod: not in this build yet.)
  backend: script
  presses_ms: [1000]

scan:
  countdown_ms: 3000        # after each prompt, before the trigger; a long press cancels
  long_press_ms: 1500       # a press held this long cancels the scan
  capture_timeout_ms: 2000  # for the frames of one trigger
  trigger_pulse_us: 1000    # width of the camera trigger pulse
  max_skew_ms: 5            # front/side sensor timestamps of the T-pose
  max_retries: 2            # re-prompts of a step whose capture or pose check failed
  idle_refresh_ms: 30000    # background plates are refreshed this often while idle

# A shell command per step to prompt the subject (audio, a display); "" = LEDs only.
prompts:
  tpose: ""
  joint: ""
  arms_side: ""

# 0 = serve until stopped. A positive count stops after that many scans (demos, tests).
exit_after_scans: 0
