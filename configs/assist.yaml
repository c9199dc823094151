# Navigation-assistance settings (t4t assist --config configs/assist.yaml).
# Defaults are the paper's (Trans4Trans, Algorithm 1) plus what its user study asked for.
# Every key is optional; a key that is not listed here is an error naming it.

cycles:                 # seconds per decision cycle, per function (paper: n = 2 s)
  obstacle: 1.0         # the user study asked for faster obstacle feedback
  transparency: 2.0
  walkable: 2.0
  object: 2.0           # search and count answers follow this cycle

thresholds:             # strict comparisons, as in Algorithm 1
  obstacle_m: 1.0       # vibration when mean valid depth < 1.0 m
  transparency: 0.5     # "glass door" etc. when its share of the image > 0.5
  walkable: 0.4         # "left" / "forward" / "right" when the best third's path share > 0.4

functions:              # each function on or off
  obstacle: true
  transparency: true
  walkable: true
  object: true
mute: false             # silence everything at once (cycles keep running)

channels:               # vibration | speech | tone
  obstacle: vibration
  transparency: speech
  walkable: speech
  object: speech
  search: speech
  count: speech

depth:
  scale: 0              # raw 16-bit units per metre; 0 = the source's own (TUM 5000, others 1000 = mm)

obstacle:
  exclude_path: false   # true: leave floor pixels out of the mean depth (paper: all valid depth)
  early_warning_frames: 3  # warn at once after this many consecutive close frames; 0 = only at cycle end

transparency:
  early_warning_frames: 3  # name the glass at once after this many consecutive frames above early_warning_ratio; 0 = off
  early_warning_ratio: 0.4 # share of the view, all glass together, for that streak (the cycle's rule keeps thresholds.transparency)

walkable:
  block_transparent: 0.2   # safety: never offer a direction whose third is more than 20% glass

object:
  min_area: 0.005       # a class in a third smaller than this share of the image is noise
  direction: true       # "chair, left, ..."
  distance: true        # "..., 1.5 metres"
  ignore: []            # class names never announced, e.g. [ceiling, wall]

search:
  target: ""            # a class name, e.g. chair; "" = off

speech:
  voice: en
  rate_wpm: 175

tone:
  frequency_hz: 880     # one fixed pitch; volume and rhythm carry the meaning
  volume: 0.8

audio:
  sample_rate: 22050

source:
  fps: 10               # frame spacing for sources without timestamps
  tum_max_difference_s: 0.02  # TUM colour/depth association (associate.py's default)

condition:              # the camera front end before the model (docs/robustness.md): a clean frame passes unchanged
  enabled: true
  impulse: true         # salt-and-pepper values replaced by their neighbourhood's median ...
  impulse_min_share: 0.004  # ... when at least this share of the values is one
  denoise: true         # sensor noise smoothed ...
  noise_threshold: 6    # ... when its estimated sigma is above this (8-bit levels)
  denoise_method: gaussian  # gaussian (about 0.5 ms a frame) | nlm (non-local means, about 40 ms: better)
  blur_per_sqrt_noise: 0.55 # gaussian: sigma = this x sqrt(noise - noise_threshold / 2) px ...
  max_blur: 3.5         # ... at most this
  levels: false         # a washed-out frame's levels stretched (off: it stretches clean views of a plain wall too) ...
  min_range: 50         # ... when its luminance range (0.5th to 99.5th percentile) is under this, to this
  max_gain: 6           # ... by at most this factor
  white_balance: false  # grey-world balance of a colour cast above max_cast (off: it also moves clean scenes)
  max_cast: 1.25

faults:                 # silence must never mean "broken": each fault is said at once, repeated, and its end too
  after_s: 0.5          # a condition (no frames, no depth, black frames, ...) that lasts this long is a fault
  repeat_s: 10          # said again this often while it lasts; 0 = only at its start
  slow_ms: 500          # "system slow" when the p95 frame processing time over the last second is above this
  dark_level: 8         # "camera blocked" when the mean brightness (0..255) of the frames stays below this
  dropped_ratio: 0.5    # "frames dropped" when this share of the last second's frames could not be read
  thermal_c: 85         # "overheating" above this CPU temperature (thermal zones); 0 = not watched

control:                # live commands (t4t assist --control stdin | evdev:/dev/input/eventN | voice)
  long_press_s: 0.6     # held this long: a long press
  double_press_s: 0.35  # a second press within this: a double press
  voice:                # --control voice (pocketsphinx, a grammar of the commands; docs/assist.md)
    wake_word: navigator     # said before every command ("navigator search chair")
    push_to_talk: false      # true: no wake word, only what is said while a 'talk' button is held (control.buttons)
    push_to_talk_max_s: 10   # held longer: not a command (a stuck button), said once; while held, sentences wait
    # confidences (docs/assist.md): the wake word and the command against free phones (log-likelihood
    # per frame; below the first: ignored, below the second: "say again"), and the margin over the
    # next best command per frame of its words ("say again" below it); an utterance under
    # noisy_below_snr_db over the noise floor is held to the noisy_* ones
    wake_threshold: -4.5
    command_threshold: -5
    margin_threshold: 0.25
    noisy_wake_threshold: -5.5
    noisy_command_threshold: -6
    noisy_margin_threshold: 0.36
    push_to_talk_noisy_command_threshold: -4.5  # push-to-talk has no wake word to pass: held to these in noise
    push_to_talk_noisy_margin_threshold: 0.4
    noisy_below_snr_db: 40
    # talk, ignored: this many seconds of the utterance that its path takes as silence or noise
    # though free phones fit them better by more than -stray_confidence a frame (speech around the
    # words, as in "the navigator on the ship checked the map")
    stray_speech_s: 0.5
    stray_confidence: -4
    denoise: true            # a noisy utterance: decoded twice after noise suppression, both must agree
    confirm: true            # obstacle/glass warnings off and mute wait for "yes"
    confirm_timeout_s: 5
    extra_classes: []        # more search/count classes (spoken = command words)
    pronunciations: {}       # CMU phones for words the model's dictionary lacks, e.g. {unmute: AH N M Y UW T}
    model_dir: /usr/share/pocketsphinx/model/en-us
    enrolled_model_dir:      # the wearer's own model from scripts/voice_enroll.sh, for quiet utterances (empty: none)
  keys:                 # terminal single keys (':' then a command and Enter types a whole command)
    m: toggle mute
    s: search next      # cycles the search target through the object classes, then off
    c: count
    r: repeat           # the last message again
    i: status           # what is on, muted, search target, camera and depth
    "1": toggle obstacle
    "2": toggle transparency
    "3": toggle walkable
    "4": toggle object
    "+": louder
    "-": quieter
    ">": faster
    "<": slower
  buttons:              # Linux input key names (evtest shows them): a command, or {short, long, double}
    BTN_SOUTH: {short: repeat, long: status}          # gamepad A
    BTN_EAST: {short: toggle mute}                     # gamepad B
    BTN_NORTH: {short: count}                          # gamepad Y
    BTN_WEST: {short: search next, long: search off}   # gamepad X
    BTN_TL: {short: quieter, long: slower}             # left shoulder
    BTN_TR: {short: louder, long: faster}              # right shoulder
    BTN_SELECT: {long: toggle transparency}            # held, so that it is never switched by accident
    BTN_START: {long: toggle obstacle}
    KEY_PAGEDOWN: {short: repeat, long: status, double: count}  # 3-button presenter clicker: forward
    KEY_PAGEUP: {short: search next, long: search off}          # back
    KEY_B: {short: toggle mute}                                  # "blank screen"
    BTN_TR2: talk       # gamepad right trigger, held while speaking: push-to-talk (control.voice.push_to_talk)
