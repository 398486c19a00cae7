# Physics-aware curation (PHUMA 4.1.2, Table 7): pipeline.curation.curate.CurationConfig.
filter:                    # zero-phase Butterworth low-pass at the clip rate (30 Hz)
  root_cutoff_hz: 3.0      # root translation
  pose_cutoff_hz: 6.0      # global orientation and body pose
  order: 4
  min_frames: 15           # shorter clips are not filtered
ground_band: 0.025         # majority-vote band (m)
ground_level: majority     # or lowest: the floor under raised platforms (set per source; pipeline/curation/ground.py)
contact:                   # pipeline/curation/contacts.py
  band: 0.025              # graded score: fraction of region points within +-band of the ground
  min_score: 0.5           # planted label: score >= min_score ...
  height_tolerance: 0.0175 # ... the region's lowest point within 1.75 cm of the ground ...
  speed_max: 0.10          # ... and its points moving horizontally slower than 10 cm/s
sole_calibration:          # sole-model sources: each region's stance height moved to the ground (pipeline/curation/sole_calibration.py)
  enabled: true
  window: 0.04             # stance frames whose region's lowest point is within 4 cm of the ground ...
  max_shift: 0.03          # ... give its height (median), moved by at most 3 cm ...
  min_frames: 15           # ... when at least this many frames qualify
planted:                   # the independent reference from the joints (pipeline/curation/planted.py)
  height_tolerance: 0.02   # ankle / toe joint within 2 cm of its stance height ...
  speed_max: 0.10          # ... moving horizontally slower than 10 cm/s
  stance_percentile: 10.0  # stance height: this percentile of the joint's height on slow frames
chunking:
  seconds: 4.0
  overlap_s: 0.5
  min_s: 1.0               # tails shorter than this are merged into the previous chunk
thresholds:
  root_jerk_max: 50.0      # m/s^3, mean over the chunk
  foot_contact_min: 0.6    # mean over frames of the max region score
  pelvis_height_min: 0.6   # m
  pelvis_height_max: 1.5   # m
  pelvis_bos_max: 0.06     # m, mean distance to the base of support
  spine1_bos_max: 0.11     # m
